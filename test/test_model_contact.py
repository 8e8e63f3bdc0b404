# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Hertz contact (eq. 1-3, 28) and EHL film (eq. 16-29) against independent numbers."""

import math

import pytest

from bearing_sim_ros.model import ehl, hertz
from bearing_sim_ros.model.geometry import SKF_6205
from bearing_sim_ros.model.simulator import BearingSimulator

E, NU = 208e9, 0.3


@pytest.fixture(scope='module')
def contacts():
    return hertz.contact(SKF_6205, 'inner', E, NU), hertz.contact(SKF_6205, 'outer', E, NU)


def test_stiffness_matches_design_sanity_numbers(contacts):
    ci, co = contacts
    assert ci.stiffness == pytest.approx(2.6e10, rel=0.03)
    assert co.stiffness == pytest.approx(2.7e10, rel=0.03)
    assert hertz.combined_stiffness(ci.stiffness, co.stiffness) == pytest.approx(9.3e9, rel=0.03)


def test_eq2_equals_brewe_hamrock_closed_form(contacts):
    # K = pi k E' sqrt(2 E R / 9) / F^1.5 (Hamrock & Brewe) must equal eq. 2 with Harris' delta*.
    for c in contacts:
        r = 1.0 / c.curvature_sum
        k_hb = (math.pi * c.ellipticity * c.reduced_modulus
                * math.sqrt(2.0 * c.second_integral * r / 9.0) / c.first_integral ** 1.5)
        assert c.stiffness == pytest.approx(k_hb, rel=1e-12)


def test_eq28_series_springs_add_deflections(contacts):
    ci, co = contacts
    k = hertz.combined_stiffness(ci.stiffness, co.stiffness)
    q = 250.0
    assert (q / k) ** (2 / 3) == pytest.approx(ci.deflection(q) + co.deflection(q), rel=1e-12)


def test_contact_ellipse_is_elongated_across_rolling(contacts):
    ci, _ = contacts
    a, b = ci.semi_axes(250.0)
    assert a / b == pytest.approx(ci.ellipticity)
    assert 0.5e-3 < a < 1.5e-3 and b < a


def test_film_numbers_at_the_design_operating_point(contacts):
    ci, _ = contacts
    u = (1750 * 2 * math.pi / 60) * SKF_6205.inner_race_radius * SKF_6205.outer_race_radius \
        / SKF_6205.pitch_diameter
    f = ehl.film(ci, 250.0, u, 0.02, 2e-8)
    assert 0.15e-6 <= f.h_central <= 0.2e-6
    assert f.h_min < f.h_central
    assert f.k_film == pytest.approx(2e10, rel=0.25)
    assert f.k_hertz == pytest.approx(8e7, rel=0.25)      # per contact (inner)
    assert f.k_film > 100 * f.k_hertz                      # EHL matters by damping, not k
    assert f.k_total < f.k_hertz                           # film in series softens slightly


def test_film_scaling_laws(contacts):
    # Hamrock-Dowson exponents: h ~ u^0.67 (central), h ~ Q^-0.067; c_r ~ eta (at fixed h).
    ci, _ = contacts
    f1 = ehl.film(ci, 250.0, 1.0, 0.02, 2e-8)
    f2 = ehl.film(ci, 250.0, 2.0, 0.02, 2e-8)
    f3 = ehl.film(ci, 500.0, 1.0, 0.02, 2e-8)
    assert f2.h_central / f1.h_central == pytest.approx(2 ** 0.67, rel=1e-9)
    assert f3.h_central / f1.h_central == pytest.approx(2 ** -0.067, rel=1e-9)
    assert f2.h_min / f1.h_min == pytest.approx(2 ** 0.68, rel=1e-9)


def test_inlet_damping_is_a_damping(contacts):
    # c_r (N s/m) from eq. 23: independent of the entrainment speed except through h_min.
    ci, _ = contacts
    f1 = ehl.film(ci, 250.0, 1.0, 0.02, 2e-8)
    f2 = ehl.film(ci, 250.0, 2.0, 0.02, 2e-8)
    assert f2.c_inlet / f1.c_inlet == pytest.approx((f2.h_min / f1.h_min) ** -1.5, rel=1e-9)


def test_operating_point_of_the_default_bearing():
    op = BearingSimulator().operating_point
    assert op.max_ball_load == pytest.approx(5 * 450 / 9, rel=0.1)   # Stribeck 5F/z
    approach = op.deflection_inner + op.deflection_outer
    assert approach == pytest.approx(9e-6, rel=0.1)
    assert op.k_total == pytest.approx(op.k_hertz_combined, rel=0.01)
    assert 100 < op.damping < 5000
