# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Hertz point contact of a ball on its raceways (paper eq. 1-3 and 28).

The paper gives the stiffness of eq. 2-3 in terms of the curvature sum and the dimensionless
deflection delta*, but not how to get them. We take the curvature sums of Harris and the
closed-form ellipticity and elliptic-integral approximations of Brewe & Hamrock (1977), which
are within 3 % of the exact values for the conformities of deep-groove bearings.

References
----------
T. A. Harris, M. N. Kotzalas, *Essential Concepts of Bearing Technology*, 5th ed., ch. 6.
D. E. Brewe, B. J. Hamrock, "Simplified solution for elliptical-contact deformation between two
elastic solids", J. Lubr. Technol. 99 (1977) 485-487.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from .geometry import BearingGeometry

HERTZ_EXPONENT = 1.5
"""n of eq. 1 for point (ball) contact."""


@dataclass(frozen=True)
class ContactGeometry:
    """Curvature and elastic constants of one ball/raceway contact (SI).

    Attributes
    ----------
    rx, ry : float
        Effective radii in the rolling (x, R' of eq. 19) and transverse (y) directions, m.
    curvature_sum : float
        Sum of principal curvatures, sum(rho), 1/m.
    ellipticity : float
        k = a / b of the contact ellipse (eq. 16, 20).
    first_integral, second_integral : float
        Complete elliptic integrals F and E (approximations of Brewe & Hamrock).
    delta_star : float
        Dimensionless deflection delta* of eq. 2-3 (Harris's definition).
    reduced_modulus : float
        E' = E / (1 - sigma^2) of eq. 18 (both bodies of the same steel), Pa.
    stiffness : float
        Hertz load-deflection constant k of eq. 2 or 3, N/m^1.5 (Q = k delta^1.5).
    """

    rx: float
    ry: float
    curvature_sum: float
    ellipticity: float
    first_integral: float
    second_integral: float
    delta_star: float
    reduced_modulus: float
    stiffness: float

    def deflection(self, load: float) -> float:
        """Elastic approach delta (m) under a normal load Q (N), inverse of eq. 1."""
        return (max(load, 0.0) / self.stiffness) ** (1.0 / HERTZ_EXPONENT)

    def semi_axes(self, load: float) -> tuple[float, float]:
        """Semi-axes (a, b) of the contact ellipse under ``load`` N, m (a transverse)."""
        r = 1.0 / self.curvature_sum
        k, e = self.ellipticity, self.second_integral
        a = (6.0 * k * k * e * load * r / (math.pi * self.reduced_modulus)) ** (1.0 / 3.0)
        return a, a / k

    def linear_stiffness(self, load: float) -> float:
        """Tangent stiffness dQ/d(delta) = 1.5 k delta^0.5 at ``load`` N, N/m."""
        return HERTZ_EXPONENT * self.stiffness * math.sqrt(self.deflection(load))


def contact(geometry: BearingGeometry, race: str, youngs_modulus: float,
            poisson_ratio: float) -> ContactGeometry:
    """Curvatures and Hertz stiffness of the inner or outer ball/raceway contact (eq. 2-3).

    Parameters
    ----------
    geometry : BearingGeometry
        Bearing dimensions.
    race : {'inner', 'outer'}
        Which raceway.
    youngs_modulus : float
        E, Pa.
    poisson_ratio : float
        sigma.
    """
    if race not in ('inner', 'outer'):
        raise ValueError(f"race must be 'inner' or 'outer', got {race!r}")
    d = geometry.ball_diameter
    g = geometry.gamma
    if race == 'inner':
        f = geometry.inner_groove_conformity
        rho_race_x = (2.0 / d) * g / (1.0 - g)        # convex raceway in rolling direction
    else:
        f = geometry.outer_groove_conformity
        rho_race_x = -(2.0 / d) * g / (1.0 + g)       # concave raceway
    rho_race_y = -1.0 / (f * d)                        # concave groove
    inv_rx = 2.0 / d + rho_race_x
    inv_ry = 2.0 / d + rho_race_y
    curvature_sum = inv_rx + inv_ry
    rx, ry = 1.0 / inv_rx, 1.0 / inv_ry
    alpha_r = ry / rx
    k = alpha_r ** (2.0 / math.pi)
    second = 1.0 + (math.pi / 2.0 - 1.0) / alpha_r
    first = math.pi / 2.0 + (math.pi / 2.0 - 1.0) * math.log(alpha_r)
    delta_star = (2.0 * first / math.pi) * (math.pi / (2.0 * k * k * second)) ** (1.0 / 3.0)
    e_reduced = youngs_modulus / (1.0 - poisson_ratio ** 2)                 # eq. 18
    stiffness = (2.0 * math.sqrt(2.0) * e_reduced
                 / (3.0 * math.sqrt(curvature_sum)) * delta_star ** -1.5)   # eq. 2-3
    return ContactGeometry(rx, ry, curvature_sum, k, first, second, delta_star, e_reduced,
                           stiffness)


def combined_stiffness(k_inner: float, k_outer: float, n: float = HERTZ_EXPONENT) -> float:
    """Series combination of the inner and outer contact constants, eq. 28.

    ``K = [(1/k_i)^(1/n) + (1/k_o)^(1/n)]^-n``, N/m^n: the two Hertz springs carry the same
    load, so their deflections add.
    """
    return ((1.0 / k_inner) ** (1.0 / n) + (1.0 / k_outer) ** (1.0 / n)) ** -n
