# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The analyzer on the physics model: simulated defects raise the right alarm and only it."""

import pytest

from bearing_sim_ros.dsp.detection import OK
from bearing_sim_ros.dsp.streaming import analyse_record
from bearing_sim_ros.model import BearingSimulator

OPERATING_POINTS = [(1750.0, 450.0), (900.0, 200.0), (3000.0, 1500.0), (1200.0, 3000.0)]


def run(location, rpm, load, seconds, config=None):
    sim = BearingSimulator({'shaft_speed_rpm': rpm, 'radial_load': load,
                            'defect.location': location})
    x = sim.step(int(seconds * sim.sample_rate))
    assert x.shape == (int(seconds * sim.sample_rate), 2)
    windows, analyzer = analyse_record(x, sim.sample_rate, sim.shaft_hz, config=config)
    return windows, {m for m, lv in analyzer.levels.items() if lv > OK}


@pytest.mark.parametrize('location', ['outer', 'inner'])
@pytest.mark.parametrize('rpm, load', OPERATING_POINTS)
def test_simulated_defect_raises_its_mode_only(location, rpm, load):
    windows, raised = run(location, rpm, load, 6.0)
    assert raised == {location}
    det = windows[-1].detections[location]
    assert det.peak_hz == pytest.approx(det.expected_hz, rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize('rpm, load', OPERATING_POINTS)
def test_healthy_simulated_bearing_raises_nothing_over_60_s(rpm, load):
    windows, raised = run('none', rpm, load, 60.0)
    assert len(windows) == 119
    assert raised == set()
    assert not any(w.changed for w in windows)

