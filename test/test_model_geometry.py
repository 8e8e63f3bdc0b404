# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Characteristic frequencies (eq. 39-40, BSF, FTF) of the CWRU SKF 6205."""

import math

import pytest

from bearing_sim_ros.model.geometry import SKF_6205, BearingGeometry, DefectFrequencies


def test_table2_at_1750_rpm_to_a_hundredth_of_a_hertz():
    f = SKF_6205.frequencies(1750 / 60)
    assert f.shaft == pytest.approx(29.17, abs=0.01)        # paper Table 2
    assert f.bpfi == pytest.approx(157.94, abs=0.01)
    assert f.bpfo == pytest.approx(104.56, abs=0.01)


def test_cwru_multiples_of_shaft_speed():
    bpfo, bpfi, bsf, ftf = SKF_6205.ratios()
    assert bpfi == pytest.approx(5.4152, abs=1e-4)
    assert bpfo == pytest.approx(3.5848, abs=1e-4)
    assert bsf == pytest.approx(2.3567, abs=1e-4)
    # CWRU prints 0.39828; the geometry gives BPFO / z = 0.39831 (CWRU rounds inconsistently).
    assert ftf == pytest.approx(0.39828, abs=5e-5)
    assert 2 * bsf == pytest.approx(4.7135, abs=2e-4)       # ball-defect line


def test_kinematic_identities():
    g = BearingGeometry(ball_diameter=10e-3, pitch_diameter=50e-3, ball_count=11,
                        contact_angle=math.radians(15))
    f = g.frequencies(25.0)
    assert f.bpfo + f.bpfi == pytest.approx(g.ball_count * f.shaft)
    assert f.bpfo == pytest.approx(g.ball_count * f.ftf)
    assert f.ball_defect == pytest.approx(2 * f.bsf)


def test_frequencies_at_no_slip_cage_speed_equal_kinematic_ones():
    shaft = 1797 / 60
    kin = SKF_6205.frequencies(shaft)
    real = DefectFrequencies.from_cage(shaft, kin.ftf, SKF_6205)
    for name in ('bpfo', 'bpfi', 'bsf', 'ftf'):
        assert getattr(real, name) == pytest.approx(getattr(kin, name), rel=1e-12)


def test_slipping_cage_lowers_bpfo_and_raises_bpfi():
    shaft = 1750 / 60
    kin = SKF_6205.frequencies(shaft)
    real = DefectFrequencies.from_cage(shaft, kin.ftf * (1 - 0.0015), SKF_6205)
    assert real.bpfo < kin.bpfo
    assert real.bpfi > kin.bpfi
