# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Who else publishes our stream: the one mistake the topics cannot show by themselves.

Two ``bearing_sim`` (or a sim and a ``replay``) in one namespace on one ROS domain publish on
the same ``vibration/accel``: every consumer receives two interleaved streams, the analyzer
resets its window on every other batch and the alarms it prints may be another process's. A
user running ``bearing-sim run`` twice, or a fleet with a forgotten ``__ns`` remap, gets
exactly that. The nodes look at the ROS graph once a second and say so by name.
"""

from __future__ import annotations

from collections import Counter

from rclpy.node import Node


def publishers_on(node: Node, topic: str) -> tuple[int, str | None]:
    """Count the publishers of ``topic``; describe them if there is more than one.

    Parameters
    ----------
    node : rclpy.node.Node
        The node asking (``topic`` is resolved in its namespace).
    topic : str
        Topic name, e.g. ``'vibration/accel'``.

    Returns
    -------
    count : int
        Publishers in the graph, this node's own included.
    hint : str or None
        Who they are and what to change, or None for at most one publisher.
    """
    resolved = node.resolve_topic_name(topic)
    infos = node.get_publishers_info_by_topic(resolved)
    if len(infos) <= 1:
        return len(infos), None
    nodes = Counter(f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos)
    names = ', '.join(name if n == 1 else f'{name} x{n}' for name, n in sorted(nodes.items()))
    # (a node killed a moment ago stays in the graph until its DDS lease ends: hence "if")
    return len(infos), (f'{len(infos)} publishers on {resolved} ({names}): if they all run, '
                        'their batches interleave; give each bearing its own namespace '
                        '(--ros-args -r __ns:=/line1/pump1) or ROS_DOMAIN_ID')
