# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bearing-sim``: the command-line entry point.

    bearing-sim run [--config FILE] [--set key=value ...] [--duration S] [--record BAG]

``run`` starts the bearing_sim and envelope_analyzer nodes (and a recorder with ``--record``)
in one process on ROS 2 and prints alarm transitions as they happen; other processes on the
same ROS domain see all topics.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import sys

from bearing_sim_ros.model.params import SPEC_BY_NAME, ParameterError, load_param_file, validate

DEMO_SCENARIO = 'demo_outer_race.yaml'


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def parse_set(items: Sequence[str]) -> dict:
    """Turn ``key=value`` strings into typed parameter values (YAML scalars)."""
    import yaml

    out = {}
    for item in items:
        key, sep, text = item.partition('=')
        if not sep or not key:
            raise CliError(f'--set {item!r}: expected key=value, e.g. --set radial_load=800')
        spec = SPEC_BY_NAME.get(key)
        if spec is None:
            raise CliError(f'--set {key}: unknown parameter (see config/skf6205.yaml for all)')
        value = text if spec.kind is str else yaml.safe_load(text)
        if spec.kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        out[key] = value
    return out


def scenario(config: str | None, sets: Sequence[str], default_config: str | None) -> dict:
    """Parameters from a config file (or the packaged default scenario) plus ``--set``."""
    values = {}
    path = config or default_config
    if path:
        try:
            values.update(load_param_file(_resolve_config(path)))
        except FileNotFoundError:
            raise CliError(f'--config {path}: no such file') from None
        except (ValueError, ParameterError) as err:
            raise CliError(f'--config {path}: {err}') from None
    values.update(parse_set(sets))
    try:
        validate(values)
    except ParameterError as err:
        raise CliError(str(err)) from None
    return values


def _resolve_config(path: str) -> str:
    """Return the path as given, or the file of that name in the package's config/."""
    import os

    if os.path.exists(path):
        return path
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (os.path.join(here, '..', 'config', path),
                      os.path.join(sys.prefix, 'share', 'bearing_sim_ros', 'config', path)):
        if os.path.exists(candidate):
            return candidate
    return path


def cmd_run(args) -> int:
    """Sim + analyzer (+ recorder) in one process until --duration or Ctrl-C."""
    values = scenario(args.config, args.set, None if args.config else DEMO_SCENARIO)
    from rclpy.parameter import Parameter

    from bearing_sim_ros.nodes.alarm_monitor import AlarmMonitor
    from bearing_sim_ros.nodes.bearing_sim import BearingSimNode
    from bearing_sim_ros.nodes.envelope_analyzer import EnvelopeAnalyzer
    from bearing_sim_ros.nodes.runtime import spin_nodes

    overrides = [Parameter(k, value=v) for k, v in values.items()]
    print(f'bearing-sim run: {values.get("defect.location", "none")} defect, '
          f'{values.get("shaft_speed_rpm", 1750.0):g} rpm, {values.get("radial_load", 450.0):g} N'
          + (f', {args.duration:g} s' if args.duration else ' (Ctrl-C to stop)'), flush=True)

    def make_nodes():
        nodes = [BearingSimNode(parameter_overrides=overrides), EnvelopeAnalyzer(),
                 AlarmMonitor(print_fn=lambda line: print(line, flush=True),
                              keep_signal=bool(args.plot))]
        if args.record:
            from bearing_sim_ros.nodes.recorder import Recorder
            nodes.append(Recorder(parameter_overrides=[Parameter('output', value=args.record)]))
        return nodes

    def finish(nodes, executor):
        for node in nodes:
            if hasattr(node, 'stop'):
                node.stop()
            if hasattr(node, 'drain'):
                node.drain(executor)
                node.close()
        monitor = nodes[2]
        print(monitor.summary(), flush=True)
        if args.plot:
            print(f'plot: {_demo_plot(args.plot, nodes[0], monitor)}', flush=True)
        if args.record:
            print(f'bag: {args.record}', flush=True)

    # The monitor prints transitions; keep the analyzer's own log for warnings.
    ros_args = ['--ros-args', '--log-level', 'envelope_analyzer:=warn']
    return spin_nodes(make_nodes, args=ros_args, on_stop=finish, duration=args.duration)


def _demo_plot(path: str, sim_node, monitor) -> str:
    """Figure of the end of a run: waveform, latest envelope spectrum, alarm timeline."""
    import math
    import os

    import numpy as np

    from bearing_sim_ros.plots import demo_figure

    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    spectrum = monitor.latest_spectrum
    freqs, amp = (spectrum[:, 0], spectrum[:, 1]) if spectrum is not None else (np.zeros(0),) * 2
    shaft_hz = monitor.shaft_rad_s / (2 * math.pi) if monitor.shaft_rad_s else None
    timeline = [(t, name.rsplit(': ', 1)[-1], new) for t, name, _old, new in monitor.transitions]
    p = sim_node.sim.params
    title = (f'{p["defect.location"]} defect, {p["shaft_speed_rpm"]:g} rpm, '
             f'{p["radial_load"]:g} N')
    samples = monitor.latest_samples[-3000:, 1]
    return demo_figure(path, samples, sim_node.sample_rate, freqs, amp, shaft_hz,
                       sim_node.sim.geometry, timeline, title, end_s=monitor.elapsed())


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of ``bearing-sim``."""
    parser = argparse.ArgumentParser(prog='bearing-sim', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True)
    run = sub.add_parser('run', help='simulate on ROS 2 in real time, analyse, print alarms',
                         description=cmd_run.__doc__)
    run.add_argument('--config', help='ROS parameter file (default: the packaged '
                     f'{DEMO_SCENARIO} scenario)')
    run.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                     help='override one parameter, e.g. --set radial_load=800 (repeatable)')
    run.add_argument('--duration', type=float, default=None,
                     help='stop after this many seconds (default: until Ctrl-C)')
    run.add_argument('--record', metavar='BAG', help='also record all topics into this bag '
                     'directory (rosbag2, MCAP)')
    run.add_argument('--plot', metavar='PNG', help='write a figure at the end: waveform, '
                     'envelope spectrum with fault lines, alarm levels over time')
    run.set_defaults(func=cmd_run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except CliError as err:
        print(f'bearing-sim: error: {err}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
