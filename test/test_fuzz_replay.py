# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The replay node under rclpy on damaged bags: refused with a message, or played in part.

The node is created in the test's own rclpy context (as ``main`` would create it) on a short
simulated bag (a bare .mcap file) damaged by byte flips, truncations, insertions and zeroed
ranges. Whatever the damage, the node either refuses the bag in its constructor with a
BagError/ValueError whose message names the file, or publishes every message of the bag:
every chunk is checked before the first message goes out, so a damage is never found half-way
through the replay. Never another exception, never a hang.
"""

from __future__ import annotations

import signal
import threading

from bag_helpers import damage
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
import pytest

from bearing_sim_ros.bag.errors import BagError

pytestmark = pytest.mark.ros


def _hung(*_):
    raise TimeoutError('the replay node hung on a damaged bag')


@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(['flip', 'truncate', 'insert', 'zero']),
       pos=st.integers(0, 10**6), data=st.binary(min_size=1, max_size=32))
def test_replay_node_on_a_damaged_bag(ros, simulated_outer_bag, tmp_path_factory,
                                      kind, pos, data):
    from rclpy.parameter import Parameter

    from bearing_sim_ros.nodes.replay import Replay

    _, name, raw = simulated_outer_bag
    path = tmp_path_factory.mktemp('bad') / name       # a bare .mcap file: no metadata.yaml
    path.write_bytes(damage(raw, kind, pos, data))
    old = signal.signal(signal.SIGALRM, _hung)
    signal.alarm(60)
    try:
        try:
            node = Replay(context=ros.context, namespace='/fuzz_replay', parameter_overrides=[
                Parameter('bag', value=str(path)),
                Parameter('as_fast_as_possible', value=True)])
        except (BagError, ValueError) as err:
            assert str(path) in str(err) or 'nothing to replay' in str(err), err
            event('refused by the constructor')
            return
        ros.add(node)
        node.play(ros.executor, threading.Event())     # a BagError now would be a late refusal
        event('played to the end')
        assert node.sent == sum(node.reader.topics[t].message_count for t in node.options.topics)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
        for n in list(ros.nodes):
            if n.get_name() == 'replay':
                ros.executor.remove_node(n)
                n.destroy_node()
                ros.nodes.remove(n)
