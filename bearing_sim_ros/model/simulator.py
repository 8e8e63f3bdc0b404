# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``BearingSimulator``: the streaming API over the bearing model.

>>> from bearing_sim_ros.model import BearingSimulator
>>> sim = BearingSimulator({'shaft_speed_rpm': 1750, 'defect.location': 'outer'})
>>> accel = sim.step(1200)          # (1200, 2) accel_x, accel_y in m/s^2 at sim.sample_rate
>>> sim.update({'shaft_speed_rpm': 1797})   # next samples at the new speed, phase-continuous

All state (shaft motion, cage speed and angles, filter and noise generator) is kept between
calls, so N calls of k samples are bit-identical to one call of N*k.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import math
from typing import Any

import numpy as np
from scipy import optimize, signal

from . import defect as defect_mod
from . import ehl, hertz, kernel, skidding
from .geometry import BearingGeometry, DefectFrequencies
from .params import SPEC_BY_NAME, ParameterError, defaults, validate
from .sensor import SensorPath

RK4_STABILITY = 2.5
"""Largest |lambda dt| we accept; RK4's real-axis limit is 2.785."""

SETTLE_SECONDS = 0.05
"""Model time run before the first sample (start-up transient, see :meth:`_settle`)."""

ANTI_ALIAS_ORDER = 8
ANTI_ALIAS_CUTOFF = 0.45
"""Anti-aliasing low-pass before sampling: Butterworth, order 8, -3 dB at 0.45 x sample rate
(5.4 kHz at 12 kHz); -30 dB at 0.65 x sample rate, where content would fold back below 5 kHz."""


def anti_aliasing_sos(sample_rate: int, substeps: int) -> np.ndarray:
    """Second-order sections of the anti-aliasing filter, designed at the step rate."""
    if substeps == 1:
        return np.array([[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]])      # nothing to decimate
    return signal.butter(ANTI_ALIAS_ORDER, ANTI_ALIAS_CUTOFF * sample_rate,
                         fs=sample_rate * substeps, output='sos')


@dataclass(frozen=True)
class OperatingPoint:
    """Quasi-static solution and linearised contact properties at the current speed/load.

    Recomputed whenever speed, load or lubricant change (not inside the time step).
    """

    shaft_speed: float          # rad/s
    displacement: tuple         # static (x, y) of the shaft, m
    ball_loads: np.ndarray      # Q_j of each ball at the reference cage angle, N
    max_ball_load: float        # N
    deflection_inner: float     # Hertz approach of the most loaded ball, m
    deflection_outer: float
    k_inner: float              # Hertz constants of eq. 2-3, N/m^1.5
    k_outer: float
    k_hertz_combined: float     # eq. 28 without film, N/m^1.5
    k_total: float              # eq. 28 with the film of eq. 26-27, N/m^1.5
    film_inner: ehl.FilmState
    film_outer: ehl.FilmState
    damping: float              # C of eq. 29, N s/m
    entrainment_speed: float    # m/s
    no_slip_cage_speed: float   # rad/s
    cage_speed: float           # equilibrium cage speed, rad/s
    inertia: float              # orbital inertia of cage + balls, kg m^2
    drag: skidding.CageDrag

    @property
    def cage_slip(self) -> float:
        """Equilibrium skidding ratio 1 - w_c / w_c0."""
        return skidding.cage_slip(self.cage_speed, self.no_slip_cage_speed)


@dataclass(frozen=True)
class StepResult:
    """Everything :meth:`BearingSimulator.step_detailed` knows about a batch.

    Attributes
    ----------
    accel : ndarray (N, 2)
        Sensor reading, accel_x, accel_y, m/s^2.
    model_accel : ndarray (N, 2)
        Shaft acceleration of eq. 36-37 before the sensor path, m/s^2.
    contact_force : ndarray (N, 2)
        Total ball contact force on the shaft, N.
    cage_speed : ndarray (N,)
        Cage angular speed, rad/s.
    loaded_balls : ndarray (N,)
        Number of balls in contact.
    impacts : ndarray (M,)
        Times, in samples from the start of the stream (fractional), at which a ball in the
        load zone crossed the centre of the defect.
    first_sample : int
        Index of the first sample of the batch in the stream.
    """

    accel: np.ndarray
    model_accel: np.ndarray
    contact_force: np.ndarray
    cage_speed: np.ndarray
    loaded_balls: np.ndarray
    impacts: np.ndarray
    first_sample: int


class BearingSimulator:
    """Streaming simulator of a ball bearing with an optional local defect.

    Parameters
    ----------
    params : mapping, optional
        Flat dict keyed by the parameter names of :mod:`.params` (the ROS parameter names);
        anything left out takes its SKF 6205 default. Node-only keys (``batch_size``,
        ``frame_id``, ``time_scale``) are accepted and ignored.

    Raises
    ------
    ParameterError
        For an unknown name or a value out of range, naming the field and its valid range.
    """

    def __init__(self, params: Mapping[str, Any] | None = None):
        self.params = validate(dict(params or {}), base=defaults(include_node=True))
        self._fixed = {k: v for k, v in self.params.items() if not SPEC_BY_NAME[k].live}
        p = self.params
        self.sample_rate: int = p['sample_rate']
        self.substeps: int = p['solver.substeps']
        self.dt = 1.0 / (self.sample_rate * self.substeps)
        self.geometry = BearingGeometry(
            ball_diameter=p['bearing.ball_diameter'], pitch_diameter=p['bearing.pitch_diameter'],
            ball_count=p['bearing.ball_count'],
            contact_angle=math.radians(p['bearing.contact_angle_deg']),
            radial_clearance=p['bearing.radial_clearance'],
            inner_groove_conformity=p['bearing.inner_groove_conformity'],
            outer_groove_conformity=p['bearing.outer_groove_conformity'])
        g = self.geometry
        self.contact_inner = hertz.contact(g, 'inner', p['bearing.youngs_modulus'],
                                           p['bearing.poisson_ratio'])
        self.contact_outer = hertz.contact(g, 'outer', p['bearing.youngs_modulus'],
                                           p['bearing.poisson_ratio'])
        offsets = 2.0 * math.pi * np.arange(g.ball_count) / g.ball_count
        self._cos_offset = np.cos(offsets)
        self._sin_offset = np.sin(offsets)
        self._p = np.zeros(kernel.N_PARAMS)
        self._state = kernel.new_state()
        self._sample = 0
        self._aa_sos = anti_aliasing_sos(self.sample_rate, self.substeps)
        self._aa_state = np.zeros((2, self._aa_sos.shape[0], 2))
        self._configure(p)
        op = self.operating_point
        self._state[kernel.STATE_X], self._state[kernel.STATE_Y] = op.displacement
        self._state[kernel.STATE_W_CAGE] = op.cage_speed
        self._sensor = SensorPath(self.sample_rate, p['sensor.resonance_hz'],
                                  p['sensor.resonance_damping'], p['sensor.resonance_gain'],
                                  p['noise.accel_std'], p['seed'])
        self._settle(SETTLE_SECONDS)

    # -- public API ---------------------------------------------------------------------------

    @property
    def samples_produced(self) -> int:
        """Number of samples returned so far (index of the next sample)."""
        return self._sample

    @property
    def time(self) -> float:
        """Simulated time of the next sample, s."""
        return self._sample / self.sample_rate

    @property
    def cage_speed(self) -> float:
        """Current cage speed, rad/s."""
        return float(self._state[kernel.STATE_W_CAGE])

    @property
    def cage_slip(self) -> float:
        """Current skidding ratio 1 - w_c / w_c0."""
        return skidding.cage_slip(self.cage_speed, self.operating_point.no_slip_cage_speed)

    @property
    def shaft_hz(self) -> float:
        """Shaft rotation frequency, Hz."""
        return self.params['shaft_speed_rpm'] / 60.0

    def frequencies(self, cage_hz: float | None = None) -> DefectFrequencies:
        """Defect frequencies at the slipping cage speed (current one unless given), Hz."""
        if cage_hz is None:
            cage_hz = self.cage_speed / (2.0 * math.pi)
        return DefectFrequencies.from_cage(self.shaft_hz, cage_hz, self.geometry)

    def step(self, n: int) -> np.ndarray:
        """Simulate ``n`` samples; return the (n, 2) sensor reading in m/s^2."""
        return self.step_detailed(n).accel

    def step_detailed(self, n: int) -> StepResult:
        """Simulate ``n`` samples and return the reading with model internals."""
        if n < 0:
            raise ValueError(f'n: number of samples must be >= 0, got {n}')
        accel = np.empty((n, 2))
        aux = np.empty((n, kernel.N_AUX))
        kernel.integrate(self._state, self._p, self._cos_offset, self._sin_offset, n,
                         self.substeps, accel, aux, self._aa_sos, self._aa_state)
        first = self._sample
        impacts = self._impacts(aux, first)
        self._sample += n
        reading = self._sensor.apply(accel)
        return StepResult(reading, accel, aux[:, kernel.AUX_FX:kernel.AUX_FY + 1].copy(),
                          aux[:, kernel.AUX_W_CAGE].copy(), aux[:, kernel.AUX_LOADED].copy(),
                          impacts, first)

    def check_update(self, changes: Mapping[str, Any]) -> dict[str, Any]:
        """Validate ``changes`` as :meth:`update` would, without applying them.

        Returns the full parameter set that :meth:`update` would install.

        Raises
        ------
        ParameterError
            Naming the parameter and why.
        """
        new = validate(dict(changes), base=self.params)
        for name in changes:
            spec = SPEC_BY_NAME[name]
            if not spec.live and not spec.node_only and new[name] != self._fixed[name]:
                live = ', '.join(s.name for s in SPEC_BY_NAME.values() if s.live)
                raise ParameterError(name, 'is fixed for the life of a simulator (create a new '
                                           f'one to change it); live parameters are: {live}')
        self._check_sensor(new)
        self._operating_point(new, new['shaft_speed_rpm'] * 2.0 * math.pi / 60.0)
        return new

    def update(self, changes: Mapping[str, Any]) -> None:
        """Change live parameters (speed, load, defect, sensor, noise) between calls.

        Angles, velocities and filter states are kept, so the stream continues with phase
        continuity. Changing a fixed parameter (geometry, sample rate, seed, solver) raises.

        Raises
        ------
        ParameterError
            Naming the parameter and why; the simulator is unchanged.
        """
        new = self.check_update(changes)
        self._configure(new)
        self._sensor.configure(new['sensor.resonance_hz'], new['sensor.resonance_damping'],
                               new['sensor.resonance_gain'], new['noise.accel_std'])
        self.params = new

    # -- internals ----------------------------------------------------------------------------

    def _settle(self, seconds: float) -> None:
        """Run the model (and the filters) before sample 0, output discarded.

        The quasi-static start has no velocity, so the shaft rattles for a few ms before it
        settles on its steady orbit; the stream should begin in steady state.
        """
        n = int(round(seconds * self.sample_rate))
        accel = np.empty((n, 2))
        aux = np.empty((n, kernel.N_AUX))
        kernel.integrate(self._state, self._p, self._cos_offset, self._sin_offset, n,
                         self.substeps, accel, aux, self._aa_sos, self._aa_state)
        self._sensor.prime(accel)

    def _configure(self, p: Mapping[str, Any]) -> None:
        """Solve the operating point and fill the kernel's parameter vector."""
        g = self.geometry
        w_s = p['shaft_speed_rpm'] * 2.0 * math.pi / 60.0
        self._check_sensor(p)
        op = self._operating_point(p, w_s)
        shape = defect_mod.DefectShape.build(
            p['defect.location'], p['defect.width'], p['defect.depth'],
            math.radians(p['defect.angle_deg']), g.ball_diameter, g.inner_race_radius,
            g.outer_race_radius)
        v = self._p
        v[kernel.P_MASS] = p['bearing.shaft_mass']
        v[kernel.P_DAMPING] = op.damping
        v[kernel.P_K] = op.k_total
        v[kernel.P_CLEARANCE] = g.radial_clearance
        v[kernel.P_LOAD_X] = 0.0
        v[kernel.P_LOAD_Y] = -p['radial_load']
        v[kernel.P_SHAFT_SPEED] = w_s
        v[kernel.P_W_NO_SLIP] = op.no_slip_cage_speed
        v[kernel.P_PITCH_RADIUS] = 0.5 * g.pitch_diameter
        v[kernel.P_INERTIA] = op.inertia
        v[kernel.P_MU_MAX] = p['lubricant.traction_max']
        v[kernel.P_MU_SLOPE] = p['lubricant.traction_slope']
        v[kernel.P_DRAG_LIN] = op.drag.linear
        v[kernel.P_DRAG_QUAD] = op.drag.quadratic
        v[kernel.P_DEFECT_KIND] = shape.kind
        v[kernel.P_DEFECT_H] = shape.h_max
        v[kernel.P_DEFECT_PHI] = shape.phi_q
        v[kernel.P_DEFECT_ANGLE] = shape.angle
        v[kernel.P_R_INNER] = g.inner_race_radius
        v[kernel.P_R_OUTER] = g.outer_race_radius
        v[kernel.P_BALL_D] = g.ball_diameter
        v[kernel.P_DT] = self.dt
        v[kernel.P_INV_MASS] = 1.0 / v[kernel.P_MASS]
        v[kernel.P_INV_INERTIA] = 1.0 / v[kernel.P_INERTIA]
        v[kernel.P_INV_BALL_D] = 1.0 / v[kernel.P_BALL_D]
        v[kernel.P_PI_OVER_PHI] = math.pi / shape.phi_q
        self.operating_point = op
        self.defect = shape

    def _check_sensor(self, p: Mapping[str, Any]) -> None:
        nyquist = 0.5 * self.sample_rate
        if not 0.0 < p['sensor.resonance_hz'] < nyquist:
            raise ParameterError('sensor.resonance_hz',
                                 f'{p["sensor.resonance_hz"]:g} Hz must lie in (0, {nyquist:g}) '
                                 f'Hz (below Nyquist of sample_rate {self.sample_rate} Hz)')

    def _operating_point(self, p: Mapping[str, Any], w_s: float) -> OperatingPoint:
        g = self.geometry
        ci, co = self.contact_inner, self.contact_outer
        k_hertz = hertz.combined_stiffness(ci.stiffness, co.stiffness)
        load = p['radial_load']
        xy, loads = static_equilibrium(k_hertz, g.radial_clearance, load, self._cos_offset,
                                       self._sin_offset)
        q_max = float(loads.max())
        u = w_s * g.inner_race_radius * g.outer_race_radius / g.pitch_diameter
        eta, alpha = p['lubricant.viscosity'], p['lubricant.pressure_viscosity']
        film_i = ehl.film(ci, q_max, u, eta, alpha)
        film_o = ehl.film(co, q_max, u, eta, alpha)
        k_total = hertz.combined_stiffness(ehl.equivalent_hertz_constant(film_i, ci, q_max),
                                           ehl.equivalent_hertz_constant(film_o, co, q_max))
        damping = p['bearing.structural_damping'] + ehl.series_damping(film_i.c_inlet,
                                                                       film_o.c_inlet)  # eq. 29
        r_m = 0.5 * g.pitch_diameter
        ball_mass = p['bearing.density'] * math.pi * g.ball_diameter ** 3 / 6.0
        ball_inertia = 0.4 * ball_mass * (0.5 * g.ball_diameter) ** 2
        # Orbit of cage and balls, plus ball spin, which follows the cage 1:1 (d w_r/d w_c
        # = (R_o - R_i)/d = 1 for a zero contact angle; cos(alpha) in general).
        spin_ratio = (g.outer_race_radius - g.inner_race_radius) / g.ball_diameter
        inertia = (p['bearing.cage_mass'] * r_m ** 2
                   + g.ball_count * (ball_mass * r_m ** 2 + ball_inertia * spin_ratio ** 2))
        drag = skidding.cage_drag(eta, p['bearing.cage_land_radius'], p['bearing.cage_land_width'],
                                  p['bearing.cage_clearance'], p['bearing.cage_eccentricity'],
                                  g.ball_count, g.ball_diameter, r_m, p['lubricant.density'],
                                  p['lubricant.ball_drag_coefficient'])
        w_c0 = skidding.no_slip_cage_speed(w_s, g.inner_race_radius, g.pitch_diameter)
        q_sum = float(loads.sum())
        mu_max, slope = p['lubricant.traction_max'], p['lubricant.traction_slope']

        def torque_balance(w_c):
            mu = skidding.traction_coefficient(r_m * (w_c0 - w_c), mu_max, slope)
            return 2.0 * r_m * mu * q_sum - drag.torque(w_c)

        w_c = optimize.brentq(torque_balance, 0.0, w_c0, xtol=1e-14, rtol=1e-15) \
            if torque_balance(0.0) > 0.0 else 0.0
        # Stiffest modes against the RK4 step: cage slip relaxation and shaft on its balls.
        lam_cage = 2.0 * r_m * r_m * slope * q_sum / inertia
        k_lin = float(np.sum(hertz.HERTZ_EXPONENT * k_total
                             * np.sqrt(np.maximum(loads / k_total, 0.0) ** (2.0 / 3.0))))
        lam_shaft = math.sqrt(k_lin / p['bearing.shaft_mass'])
        worst = max(lam_cage, lam_shaft) * self.dt
        if worst > RK4_STABILITY:
            raise ParameterError('solver.substeps',
                                 f'{self.substeps} RK4 steps per sample are too few for '
                                 f'radial_load {load:g} N (|lambda dt| = {worst:.2f} > '
                                 f'{RK4_STABILITY}); use at least '
                                 f'{math.ceil(self.substeps * worst / RK4_STABILITY)} or a '
                                 'lighter load')
        return OperatingPoint(w_s, xy, loads, q_max, ci.deflection(q_max), co.deflection(q_max),
                              ci.stiffness, co.stiffness, k_hertz, k_total, film_i, film_o,
                              damping, u, w_c0, w_c, inertia, drag)

    def _impacts(self, aux: np.ndarray, first: int) -> np.ndarray:
        """Fractional sample times at which a loaded ball crossed the defect's centre."""
        shape = self.defect
        n = aux.shape[0]
        if shape.kind == defect_mod.NONE or n == 0:
            return np.empty(0)
        # Angle histories up to and including the state after the batch (the next batch's
        # first sample), so a crossing on a batch boundary is found exactly once.
        cage = np.concatenate((aux[:, kernel.AUX_CAGE], [self._state[kernel.STATE_CAGE]]))
        shaft = np.concatenate((aux[:, kernel.AUX_SHAFT], [self._state[kernel.STATE_SHAFT]]))
        spin = np.concatenate((aux[:, kernel.AUX_SPIN], [self._state[kernel.STATE_SPIN]]))
        xs = np.concatenate((aux[:, kernel.AUX_X], [self._state[kernel.STATE_X]]))
        ys = np.concatenate((aux[:, kernel.AUX_Y], [self._state[kernel.STATE_Y]]))
        z = self.geometry.ball_count
        times = []
        centre = 0.5 * shape.phi_q
        if shape.kind in (defect_mod.OUTER, defect_mod.INNER):
            base = cage - shape.angle if shape.kind == defect_mod.OUTER else cage - shaft
            if shape.kind == defect_mod.INNER:
                base = base - shape.angle
            balls = range(z)
            phases = [np.unwrap(base + 2.0 * math.pi * i / z - centre) for i in balls]
        else:
            balls = [0, 0]
            phases = [np.unwrap(spin - shape.angle - centre),
                      np.unwrap(spin - shape.angle - math.pi - centre)]
        for i, ph in zip(balls, phases, strict=True):
            turns = np.floor(ph / (2.0 * math.pi))
            idx = np.nonzero(np.diff(turns) != 0)[0]
            for k in idx:
                target = 2.0 * math.pi * max(turns[k], turns[k + 1])
                frac = (target - ph[k]) / (ph[k + 1] - ph[k])
                theta = cage[k] + 2.0 * math.pi * i / z
                compression = (xs[k] * math.sin(theta) + ys[k] * math.cos(theta)
                               - self.geometry.radial_clearance)
                if compression > 0.0:
                    times.append(first + k + frac)
        return np.sort(np.asarray(times))


def static_equilibrium(k: float, clearance: float, load: float, cos_offset: np.ndarray,
                       sin_offset: np.ndarray, cage_angle: float = 0.0):
    """Quasi-static shaft position under a radial load towards -y (eq. 4, 11, 36-38 at rest).

    Newton iteration on ``sum_j k delta_j^1.5 (sin theta_j, cos theta_j) = (0, -load)``.

    Returns
    -------
    ((x, y), ball_loads) : displacement in m and the load of each ball in N.
    """
    theta = cage_angle + np.arctan2(sin_offset, cos_offset)
    s, c = np.sin(theta), np.cos(theta)
    # Start as if the single bottom ball carried the whole load.
    x, y = 0.0, -(clearance + (load / k) ** (2.0 / 3.0))
    for _ in range(100):
        delta = x * s + y * c - clearance
        on = delta > 0.0
        d = np.where(on, delta, 0.0)
        q = k * d ** 1.5
        fx, fy = float(np.sum(q * s)), float(np.sum(q * c))
        kd = np.where(on, 1.5 * k * np.sqrt(d), 0.0)
        jac = np.array([[np.sum(kd * s * s), np.sum(kd * s * c)],
                        [np.sum(kd * s * c), np.sum(kd * c * c)]])
        res = np.array([fx - 0.0, fy + load])
        step = np.linalg.lstsq(jac, -res, rcond=None)[0]
        x += step[0]
        y += step[1]
        if abs(step[0]) + abs(step[1]) < 1e-16:
            break
    delta = np.maximum(x * s + y * c - clearance, 0.0)
    return (x, y), k * delta ** 1.5
