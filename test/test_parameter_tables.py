# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""docs/PARAMETERS.md is what the schemas give (issue 13: tables generated, not typed)."""

from bearing_sim_ros.dsp import config as analyzer
from bearing_sim_ros.interface import tables
from bearing_sim_ros.model import params as sim


def test_the_committed_reference_is_up_to_date():
    assert tables.REFERENCE.read_text(encoding='utf-8') == tables.reference(), (
        'docs/PARAMETERS.md is out of date: run python -m bearing_sim_ros.interface.tables')
    assert tables.main(['--check']) == 0


def test_every_parameter_of_every_node_is_in_it():
    from bearing_sim_ros.nodes import recorder, replay
    text = tables.reference()
    for specs in (sim.SPECS, analyzer.SCHEMA.specs, recorder.SPECS, replay.SPECS):
        for spec in specs:
            assert f'| `{spec.name}` |' in text, spec.name


def test_a_row_says_default_range_and_whether_live():
    text = tables.reference()
    assert ('| `radial_load` | `450.0` | float in [10, 4000] N | yes | Radial load on the shaft, '
            "acting towards 6 o'clock (-y) |") in text
    assert '| `sample_rate` | `12000` | int in [1000, 200000] Hz | no |' in text
    assert '| `topics` | `[vibration/, /diagnostics]` | list of strings | no |' in text
