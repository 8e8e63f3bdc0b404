# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bearing-sim``: the demo end to end, and its error paths."""

import subprocess
import sys

import pytest

from bearing_sim_ros.cli import CliError, parse_set


def bearing_sim(*args, timeout=120):
    return subprocess.run([sys.executable, '-m', 'bearing_sim_ros.cli', *args],
                          capture_output=True, text=True, timeout=timeout)


@pytest.mark.ros
def test_run_demo_raises_the_outer_race_alarm_and_records(tmp_path):
    bag = tmp_path / 'demo_bag'
    out = bearing_sim('run', '--duration', '9', '--record', str(bag))
    assert out.returncode == 0, out.stdout + out.stderr
    assert 'outer race: WARN -> ERROR' in out.stdout or 'outer race: OK -> ERROR' in out.stdout, \
        out.stdout
    assert 'final alarm levels:' in out.stdout
    final = out.stdout.split('final alarm levels:')[1]
    assert 'outer race ERROR' in final and 'inner race OK' in final
    assert (bag / 'metadata.yaml').is_file()


@pytest.mark.ros
def test_run_healthy_raises_nothing():
    out = bearing_sim('run', '--config', 'demo_healthy.yaml', '--set', 'radial_load=800',
                      '--duration', '6')
    assert out.returncode == 0, out.stderr
    assert 'WARN' not in out.stdout and 'ERROR' not in out.stdout, out.stdout
    assert '800 N' in out.stdout


@pytest.mark.parametrize('args, fragment', [
    (['run', '--config', 'no/such/file.yaml'], 'no such file'),
    (['run', '--set', 'radial_load'], 'expected key=value'),
    (['run', '--set', 'radial_load=-3'], 'radial_load'),
    (['run', '--set', 'warp_drive=1'], 'unknown parameter'),
    (['run', '--set', 'defect.location=cage'], 'defect.location'),
])
def test_errors_are_one_clear_line_with_status_2(args, fragment):
    out = bearing_sim(*args)
    assert out.returncode == 2
    assert fragment in out.stderr
    assert 'Traceback' not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_parse_set_types_values_from_the_schema():
    assert parse_set(['shaft_speed_rpm=1797', 'defect.location=inner', 'seed=3']) == {
        'shaft_speed_rpm': 1797.0, 'defect.location': 'inner', 'seed': 3}
    assert isinstance(parse_set(['shaft_speed_rpm=1797'])['shaft_speed_rpm'], float)
    with pytest.raises(CliError):
        parse_set(['=3'])


def test_help_lists_the_subcommand():
    out = bearing_sim('--help')
    assert out.returncode == 0 and 'run' in out.stdout
