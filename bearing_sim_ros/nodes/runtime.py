# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Process entry helper shared by the nodes: spin until SIGINT or SIGTERM, then clean up.

rclpy's own SIGTERM handling chains to the default handler, which can kill the process before
``finally`` blocks run (a recorder would lose its bag). Here both signals just set a flag; the
executor spins with a short timeout, notices it, and every node is destroyed in order.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import signal
import sys
import threading
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions


def init_rclpy(args=None) -> str | None:
    """``rclpy.init`` without rclpy's signal handlers; an error text for bad ROS arguments."""
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as err:  # rclpy._rclpy_pybind11.RCLError
        return (f'error: invalid ROS arguments ({err}); values with ":=" or spaces need '
                'quotes, e.g. -p "remap:=[\'/a:=/b\']"')
    return None


def stop_on_signals() -> threading.Event:
    """Make SIGINT and SIGTERM set the returned event instead of raising.

    Nodes spin until the event is set and then finish their work (close the bag, let the last
    messages be acknowledged): a signal never interrupts a write half-way. A second signal
    raises KeyboardInterrupt as usual, for a user who really wants out.
    """
    stop = threading.Event()

    def handler(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop


def spin_nodes(make_nodes: Callable[[], Sequence[Node]], args=None,
               on_stop: Callable[[Sequence[Node], SingleThreadedExecutor], None] | None = None,
               duration: float | None = None) -> int:
    """Create nodes with ``make_nodes`` and spin them until SIGINT/SIGTERM.

    Parameters
    ----------
    make_nodes : callable
        Returns the nodes to spin (called after ``rclpy.init``).
    args : list of str, optional
        Command-line arguments (``--ros-args`` ...), as for ``rclpy.init``.
    on_stop : callable, optional
        Called with the nodes and the executor after spinning stops and before the nodes are
        destroyed (e.g. to drain a recorder).
    duration : float, optional
        Stop by itself after this many seconds.

    Returns
    -------
    int
        Process exit status: 0 after a signal, 1 if the nodes could not be created, 2 for
        invalid ROS arguments.
    """
    error = init_rclpy(args)
    if error:
        print(error, file=sys.stderr)
        return 2
    previous = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    stop = stop_on_signals()
    executor = SingleThreadedExecutor()
    nodes: Sequence[Node] = ()
    status = 0
    try:
        nodes = make_nodes()
        for node in nodes:
            executor.add_node(node)
        deadline = None if duration is None else time.monotonic() + duration
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
            if deadline is not None and time.monotonic() >= deadline:
                break
    except ExternalShutdownException:
        pass
    except SystemExit as err:            # a node refused its configuration
        print(err, file=sys.stderr)
        status = 1
    finally:
        if on_stop is not None and nodes:
            on_stop(nodes, executor)
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown(timeout_sec=2.0)
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return status
