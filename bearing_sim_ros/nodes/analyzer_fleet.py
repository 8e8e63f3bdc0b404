# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``analyzer_fleet``: one ``envelope_analyzer`` per bearing, all in one process.

    ros2 run bearing_sim_ros analyzer_fleet --ros-args --params-file FLEET.yaml

The fleet file is the one ``bearing_fleet`` reads: an analyzer runs in every namespace of a
``/<namespace>/envelope_analyzer`` entry (its overrides on top of the defaults) or, if the file
has none, in every namespace of a ``/<namespace>/bearing_sim`` entry. Each analyzer is a full
``envelope_analyzer`` node (topics, parameters, ``/diagnostics`` statuses, alarms); they share
one DDS participant, one executor and the process-wide FFT plans and frequency tables.
"""

from __future__ import annotations

import sys

from bearing_sim_ros.dsp import config as dsp_config
from bearing_sim_ros.fleet import FleetFileError, bearings_of
from bearing_sim_ros.nodes.envelope_analyzer import EnvelopeAnalyzer
from bearing_sim_ros.nodes.runtime import (
    events_executor,
    exit_if_help,
    make_in_namespaces,
    params_files,
    spin_nodes,
)


def analyzer_namespaces(files: list[str]) -> tuple[list[str], bool]:
    """Namespaces of the analyzers: their own entries, else the bearings' (then False)."""
    own = bearings_of(files, 'envelope_analyzer', required=False)
    return (own, True) if own else (bearings_of(files, 'bearing_sim'), False)


def main(args=None) -> None:
    """Entry point of ``ros2 run bearing_sim_ros analyzer_fleet``."""
    argv = sys.argv[1:] if args is None else list(args)
    exit_if_help(argv, __doc__, 'analyzer_fleet', dsp_config.SPECS.values())
    try:
        namespaces, own_entries = analyzer_namespaces(params_files(argv))
    except FleetFileError as err:
        print(f'analyzer_fleet: {err}', file=sys.stderr)
        sys.exit(2)
    # A file with only bearing entries is the plant's list, not the analyzers' parameters.
    sys.exit(spin_nodes(lambda: make_in_namespaces(namespaces, EnvelopeAnalyzer), args=argv,
                        name='analyzer_fleet', executor_factory=events_executor,
                        check_files=own_entries))


if __name__ == '__main__':
    main()
