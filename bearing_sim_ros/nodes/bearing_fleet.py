# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bearing_fleet``: many simulated bearings in one process and one DDS participant.

    ros2 run bearing_sim_ros bearing_fleet [--threads N] --ros-args --params-file FLEET.yaml

The fleet file is a ROS parameter file with one entry ``/<namespace>/bearing_sim`` per bearing
(its overrides on top of the defaults, ``ros__parameters: {}`` for none; ``/**`` applies to
all), e.g. config/fleet_example.yaml. Each bearing is a full ``bearing_sim`` node in its own
namespace: the same topics, parameters (live ones settable as on ``bearing_sim``), ground
truth and ``/diagnostics`` stream status. One pacing clock drives them all; due batches are
stepped in parallel on a pool of ``--threads`` threads (default: the cores this process may
use; the model's Numba kernel releases the GIL). A bearing that falls behind is counted in its
stream status (overruns, lag) and catches up; no sample is dropped.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
import os
import sys
import threading

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from bearing_sim_ros.fleet import FleetFileError, bearings_of
from bearing_sim_ros.model.params import SPECS
from bearing_sim_ros.nodes.bearing_sim import BearingSimNode, read_only
from bearing_sim_ros.nodes.runtime import (
    events_executor,
    exit_if_help,
    make_in_namespaces,
    params_files,
    spin_nodes,
    split_arguments,
)
from bearing_sim_ros.pacing import PacedLoop
from bearing_sim_ros.signals import StopRequest


def usable_cores() -> int:
    """Cores this process may run on (its affinity mask; the cpu count where there is none)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:   # not on Linux
        return os.cpu_count() or 1


def parse_own_arguments(argv: Sequence[str]) -> argparse.Namespace:
    """Parse the fleet's own arguments (those before ``--ros-args``)."""
    parser = argparse.ArgumentParser(prog='bearing_fleet', add_help=False)
    parser.add_argument('--threads', type=int, default=0)
    own = split_arguments(argv)[0]
    options, unknown = parser.parse_known_args(own)
    if unknown:
        parser.exit(2, f'bearing_fleet: error: unrecognised arguments: {" ".join(unknown)}\n')
    if not 0 <= options.threads <= 256:
        parser.exit(2, f'bearing_fleet: error: --threads {options.threads} is out of range '
                       '[0, 256] (0 = the usable cores)\n')
    return options


def run_paced(threads: int):
    """Return a ``spin_nodes`` run: one pacing loop for the bearings, the executor for ROS."""
    def run(nodes: Sequence[Node], executor: SingleThreadedExecutor, stop: StopRequest) -> int:
        with ThreadPoolExecutor(max_workers=threads, thread_name_prefix='bearing') as pool:
            loop = PacedLoop(nodes, pool)       # type: ignore[arg-type]
            failure: list[BaseException] = []

            def pace() -> None:
                try:
                    loop.run()
                except BaseException as err:   # noqa: BLE001 - reported by the main thread
                    failure.append(err)
            # Bearings due all at once would make one burst per batch period, the last of
            # them late by the whole burst: spread their origins over one period instead.
            period = min(n.pacer.batch_seconds for n in nodes)     # type: ignore[attr-defined]
            for i, node in enumerate(nodes):
                node.start_pacing(i * period / len(nodes))  # type: ignore[attr-defined]
            thread = threading.Thread(target=pace, name='fleet_pacer', daemon=True)
            thread.start()
            try:
                while not stop.is_set() and rclpy.ok() and thread.is_alive():
                    executor.spin_once(timeout_sec=0.1)
            finally:
                loop.stop()
                thread.join(timeout=10.0)
            if failure:
                raise failure[0]
        return 0
    return run


def main(args=None) -> None:
    """Entry point of ``ros2 run bearing_sim_ros bearing_fleet``."""
    argv = sys.argv[1:] if args is None else list(args)
    exit_if_help(argv, __doc__, 'bearing_fleet', SPECS, read_only, options='[--threads N]')
    options = parse_own_arguments(argv)
    try:
        namespaces = bearings_of(params_files(argv), 'bearing_sim')
    except FleetFileError as err:
        print(f'bearing_fleet: {err}', file=sys.stderr)
        sys.exit(2)
    threads = options.threads or usable_cores()

    def report(nodes: Sequence[Node], _executor) -> None:
        for node in nodes:
            node.stop()                         # type: ignore[attr-defined]
        total = sum(n.sim.samples_produced for n in nodes)      # type: ignore[attr-defined]
        overruns = sum(n.overruns for n in nodes)                # type: ignore[attr-defined]
        print(f'[bearing_fleet] {len(nodes)} bearings stopped after {total} samples '
              f'({overruns} overruns)', file=sys.stderr)

    # rcl reads only what follows --ros-args, so --threads can stay in the list.
    sys.exit(spin_nodes(lambda: make_in_namespaces(namespaces, BearingSimNode, paced=False),
                        args=argv, on_stop=report, run=run_paced(threads), name='bearing_fleet',
                        executor_factory=events_executor))


if __name__ == '__main__':
    main()
