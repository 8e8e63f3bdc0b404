# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""config/*.yaml, the launch file and the parameter schema agree with each other."""

import ast

from conftest import REPO_ROOT
import pytest

from bearing_sim_ros.model import BearingSimulator
from bearing_sim_ros.model.params import SPECS, ParameterError, defaults, load_param_file, validate

CONFIG = REPO_ROOT / 'config'


def test_skf6205_yaml_lists_every_parameter_at_its_default():
    assert load_param_file(CONFIG / 'skf6205.yaml') == defaults(include_node=True)


@pytest.mark.parametrize('name, location', [('demo_healthy.yaml', 'none'),
                                            ('demo_outer_race.yaml', 'outer'),
                                            ('demo_inner_race.yaml', 'inner')])
def test_demo_scenarios_are_valid_and_say_what_they_are(name, location):
    values = load_param_file(CONFIG / name)
    assert values['defect.location'] == location
    BearingSimulator(values).step(10)


def test_param_file_errors_name_the_parameter(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    radial_load: -3.0\n')
    with pytest.raises(ParameterError, match='radial_load'):
        load_param_file(bad)
    bad.write_text('just a string\n')
    with pytest.raises(ValueError, match='not a ROS parameter file'):
        load_param_file(bad)
    nested = tmp_path / 'nested.yaml'
    nested.write_text('bearing_sim:\n  ros__parameters:\n    defect:\n      location: ball\n')
    assert load_param_file(nested) == {'defect.location': 'ball'}


def test_param_file_entries_for_other_nodes_are_left_out_as_ros_does(tmp_path):
    config = tmp_path / 'plant.yaml'
    config.write_text('/line1/pump1/bearing_sim:\n  ros__parameters:\n    radial_load: 800.0\n'
                      'envelope_analyzer:\n  ros__parameters:\n    min_snr_db: 9.0\n'
                      '/**/bearing_*:\n  ros__parameters:\n    seed: 7\n')
    assert load_param_file(config) == {'radial_load': 800.0, 'seed': 7}
    other = tmp_path / 'other.yaml'
    other.write_text('other_node:\n  ros__parameters:\n    radial_load: 800.0\n')
    with pytest.raises(ValueError, match=r"no entry for the bearing_sim node \(entries: "
                                         r"'other_node'\); use \"/\*\*:\" or"):
        load_param_file(other)


def test_param_file_that_is_not_yaml_says_where(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters: [1, 2\n')
    with pytest.raises(ValueError, match=r'not valid YAML \(line 3\)'):
        load_param_file(bad)
    bad.write_bytes(b'\xff\xfe\x00garbage')
    with pytest.raises(ValueError, match='not'):
        load_param_file(bad)


def test_every_spec_documents_itself():
    for spec in SPECS:
        assert spec.description and spec.range_text()
        validate({spec.name: spec.default})


def test_launch_file_uses_installed_executable_and_config():
    tree = ast.parse((REPO_ROOT / 'launch' / 'bearing_sim.launch.py').read_text())
    names = {n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
             and isinstance(n.value, str)}
    assert {'bearing_sim_ros', 'bearing_sim', 'skf6205.yaml'} <= names
    funcs = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert 'generate_launch_description' in funcs
    setup = (REPO_ROOT / 'setup.py').read_text()
    assert "'bearing_sim = bearing_sim_ros.nodes.bearing_sim:main'" in setup
