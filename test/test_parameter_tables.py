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
    for schema in (sim.SCHEMA, analyzer.SCHEMA, recorder.SCHEMA, replay.SCHEMA):
        for spec in schema:
            assert f'| `{spec.name}` |' in text, spec.name


def test_a_row_says_default_range_and_whether_live():
    text = tables.reference()
    assert ('| `radial_load` | `450.0` | float in [10, 4000] N | yes | Radial load on the shaft, '
            "acting towards 6 o'clock (-y) |") in text
    assert '| `sample_rate` | `12000` | int in [1000, 200000] Hz | no |' in text
    assert '| `topics` | `[vibration/, /diagnostics]` | list of strings | no |' in text


def test_the_bag_nodes_tables_are_schemas_with_their_checks():
    import pytest

    from bearing_sim_ros.interface.schema import ParameterError, Schema
    from bearing_sim_ros.nodes import recorder, replay
    assert isinstance(recorder.SCHEMA, Schema) and recorder.SCHEMA.node == 'recorder'
    assert isinstance(replay.SCHEMA, Schema) and replay.SCHEMA.node == 'replay'
    assert recorder.SCHEMA.specs == recorder.SPECS and replay.SCHEMA.specs == replay.SPECS
    with pytest.raises(ParameterError, match=r'^sim_node: empty; give the name'):
        recorder.SCHEMA.validate({'sim_node': ''})
    with pytest.raises(ParameterError, match=r"^topics: 'bad ns/': topic name"):
        recorder.SCHEMA.validate({'topics': ['vibration/', 'bad ns/']})
    with pytest.raises(ParameterError, match=r'^bag: empty; give the bag directory'):
        replay.SCHEMA.validate({})
    assert replay.SCHEMA.validate({'bag': 'run1'})['rate'] == 1.0
