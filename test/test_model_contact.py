# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Hertz contact (eq. 1-3, 28), EHL film (eq. 16-29) and the preloaded contact, checked.

Each against a reference computed another way: the exact Hertz solution, another published film
formula, and Harris's closed form for a thrust-loaded deep-groove bearing.
"""

import math

import numpy as np
import pytest
from references import harris_thrust_contact_angle
from scipy import optimize, special

from bearing_sim_ros.model import ehl, hertz
from bearing_sim_ros.model.geometry import SKF_6205
from bearing_sim_ros.model.simulator import BearingSimulator, ContactLayout, static_equilibrium

E, NU = 208e9, 0.3


@pytest.fixture(scope='module')
def contacts():
    return hertz.contact(SKF_6205, 'inner', E, NU), hertz.contact(SKF_6205, 'outer', E, NU)


def exact_hertz(rx: float, ry: float, load: float) -> tuple[float, float, float]:
    """Exact Hertz point contact (Johnson, *Contact Mechanics*, sec. 3.5 and 4.2).

    Surfaces separated by x^2/(2 rx) + y^2/(2 ry), ry > rx, two steel bodies. The ellipse's
    semi-axes a (along y) > b satisfy ``ry / rx = ((a/b)^2 E(e) - K(e)) / (K(e) - E(e))`` with
    e^2 = 1 - (b/a)^2; then ``b / rx = ... `` follows from the load, and the approach is
    ``delta = p0 b K(e) / E*`` with ``P = 2/3 pi a b p0``.

    Returns (ellipticity a/b, approach delta in m, semi-axis a in m).
    """
    e_star = E / (2.0 * (1.0 - NU ** 2))

    def ratio(k):
        m = 1.0 - 1.0 / (k * k)
        return (k * k * special.ellipe(m) - special.ellipk(m)) / (
            special.ellipk(m) - special.ellipe(m)) - ry / rx

    k = optimize.brentq(ratio, 1.0 + 1e-9, 100.0, xtol=1e-14)
    m = 1.0 - 1.0 / (k * k)
    big_k, big_e = special.ellipk(m), special.ellipe(m)
    # Curvature along the major axis: 1 / (2 ry) = p0 b (K - E) / (E* a^2 e^2) (Johnson 3.41).
    # With p0 = 3 P / (2 pi a b) and a = k b this fixes b.
    e2 = m
    b = (3.0 * load * ry * (big_k - big_e) / (math.pi * e_star * k ** 3 * e2)) ** (1.0 / 3.0)
    a = k * b
    p0 = 3.0 * load / (2.0 * math.pi * a * b)
    return k, p0 * b * big_k / e_star, a


@pytest.mark.parametrize('race', [0, 1])
def test_brewe_hamrock_contact_agrees_with_the_exact_hertz_solution(contacts, race):
    # The code uses the Brewe-Hamrock closed forms (within ~3 % of exact for these
    # conformities); the reference solves Hertz's equations with scipy's elliptic integrals.
    c = contacts[race]
    load = 250.0
    k, delta, a = exact_hertz(c.rx, c.ry, load)
    assert c.ellipticity == pytest.approx(k, rel=0.03)
    assert c.deflection(load) == pytest.approx(delta, rel=0.03)
    assert c.semi_axes(load)[0] == pytest.approx(a, rel=0.03)
    # So the load-deflection constant of eq. 2-3, too.
    assert c.stiffness == pytest.approx(load / delta ** 1.5, rel=0.05)


def test_eq28_series_springs_add_deflections(contacts):
    ci, co = contacts
    k = hertz.combined_stiffness(ci.stiffness, co.stiffness)
    q = 250.0
    assert (q / k) ** (2 / 3) == pytest.approx(ci.deflection(q) + co.deflection(q), rel=1e-12)


def chittenden_central_film(contact, load, speed, viscosity, alpha):
    """Central film thickness after Chittenden, Dowson, Dunn & Taylor.

    Proc. R. Soc. A 397 (1985) 245-269, entrainment along the minor axis: another fit to other
    numerical solutions than Hamrock & Dowson's eq. 20.
    """
    e_red = E / (1.0 - NU ** 2)
    u = viscosity * speed / (e_red * contact.rx)
    g = alpha * e_red
    w = load / (e_red * contact.rx ** 2)
    return (4.31 * u ** 0.68 * g ** 0.49 * w ** -0.073
            * (1.0 - math.exp(-1.23 * (contact.ry / contact.rx) ** (2.0 / 3.0))) * contact.rx)


@pytest.mark.parametrize('load, speed', [(50.0, 1.7), (250.0, 1.7), (1000.0, 5.0)])
def test_hamrock_dowson_film_agrees_with_chittenden_et_al(contacts, load, speed):
    # Two published fits to different numerical solutions agree within ~15 %; a wrong
    # dimensionless group (U, G, W, R_x) would be off by orders of magnitude.
    for c in contacts:
        f = ehl.film(c, load, speed, 0.02, 2e-8)
        assert f.h_central == pytest.approx(chittenden_central_film(c, load, speed, 0.02, 2e-8),
                                            rel=0.2)
        assert 0.5 * f.h_central < f.h_min < f.h_central


def test_film_is_stiff_against_the_contact_and_damps_through_its_inlet(contacts):
    ci, _ = contacts
    u = (1750 * 2 * math.pi / 60) * SKF_6205.inner_race_radius * SKF_6205.outer_race_radius \
        / SKF_6205.pitch_diameter
    f = ehl.film(ci, 250.0, u, 0.02, 2e-8)
    assert f.k_film > 100 * f.k_hertz                      # EHL matters by damping, not k
    assert f.k_total < f.k_hertz                           # film in series softens slightly
    assert 100.0 < f.c_inlet < 5000.0                      # N s/m, one contact


def test_inlet_damping_is_a_damping(contacts):
    # c_r (N s/m) of eq. 23: its speed dependence is only through h_min (eq. 25 as printed
    # would grow with the entrainment speed).
    ci, _ = contacts
    f1 = ehl.film(ci, 250.0, 1.0, 0.02, 2e-8)
    f2 = ehl.film(ci, 250.0, 2.0, 0.02, 2e-8)
    assert f2.c_inlet < f1.c_inlet


@pytest.mark.parametrize('clearance, axial', [(20e-6, 100.0), (4e-6, 100.0), (4e-6, 500.0)])
def test_thrust_loaded_contact_angle_matches_harris(contacts, clearance, axial):
    ci, co = contacts
    k = hertz.combined_stiffness(ci.stiffness, co.stiffness)
    free = (0.52 + 0.52 - 1.0) * SKF_6205.ball_diameter
    theta = 2 * np.pi * np.arange(9) / 9
    layout = ContactLayout(k, free, free - 0.5 * clearance, theta)
    (x, y, s), loads, angles = static_equilibrium(layout, 0.0, axial)
    expected, free_angle = harris_thrust_contact_angle(9, k, free, clearance, axial)
    assert angles == pytest.approx(np.full(9, expected), rel=1e-6)
    assert expected > free_angle                             # the load turns the contact
    assert np.sum(loads * np.sin(angles)) == pytest.approx(axial, rel=1e-9)
    assert abs(x) < 1e-12 and abs(y) < 1e-12


def test_operating_point_of_the_default_bearing():
    op = BearingSimulator().operating_point
    # 450 N radial over a 100 N axial preload: the balls in the lower half carry the radial
    # load, all of them the preload; the radial components balance the load.
    radial = op.ball_loads * np.cos(op.contact_angles)
    theta = 2 * np.pi * np.arange(9) / 9
    assert np.sum(radial * np.cos(theta)) == pytest.approx(-450.0, rel=1e-6)
    assert np.sum(op.ball_loads * np.sin(op.contact_angles)) == pytest.approx(100.0, rel=1e-6)
    # The preload spreads the load over more balls than Stribeck's 5 F / z (zero clearance).
    assert 450 / 9 < op.max_ball_load < 5 * 450 / 9
    assert op.k_total == pytest.approx(op.k_hertz_combined, rel=0.01)
    assert 100 < op.contact_damping < 5000


@pytest.mark.parametrize('rpm', [1095.0, 1730.0, 2090.0, 2960.0, 3190.0])
def test_static_equilibrium_converges_where_the_line_search_stalled(rpm):
    # At these speeds Newton's method reached the minimum to femtometres while the residual
    # force stayed at round-off above its tolerance ("no static equilibrium found"; 1730 rpm
    # is CWRU's 3 hp speed). The balance must still hold to the load's precision.
    op = BearingSimulator({'shaft_speed_rpm': rpm}).operating_point
    radial = op.ball_loads * np.cos(op.contact_angles)
    theta = 2 * np.pi * np.arange(9) / 9
    assert np.sum(radial * np.cos(theta)) == pytest.approx(-450.0, rel=1e-6)
    assert np.sum(op.ball_loads * np.sin(op.contact_angles)) == pytest.approx(100.0, rel=1e-6)
