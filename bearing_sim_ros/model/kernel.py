# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Equations of motion (eq. 36-37 + the cage degree of freedom) and their RK4 integrator.

State, in SI units (``STATE_*`` indices):
    x, y      inner race / shaft centre displacement, m (y up, load towards -y)
    vx, vy    its velocity, m/s
    cage      cage angle theta_c (ball i sits at theta_c + 2 pi i / z), rad
    w_cage    cage angular speed, rad/s
    spin      spin angle of the balls relative to the cage, rad (for a ball defect)
    shaft     shaft angle, rad (advanced exactly at the imposed speed, not integrated)

Angles are measured from +y (12 o'clock) towards +x, as in eq. 4: a ball at angle theta is
compressed by ``x sin(theta) + y cos(theta) - c'``.

The per-sample output is the acceleration at each sample instant (the RK4 k1 of the step that
starts there), so consecutive calls continue exactly where the previous one stopped.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

# Parameter vector layout.
P_MASS, P_DAMPING, P_K, P_CLEARANCE, P_LOAD_X, P_LOAD_Y = 0, 1, 2, 3, 4, 5
P_SHAFT_SPEED, P_W_NO_SLIP, P_PITCH_RADIUS, P_INERTIA = 6, 7, 8, 9
P_MU_MAX, P_MU_SLOPE, P_DRAG_LIN, P_DRAG_QUAD = 10, 11, 12, 13
P_DEFECT_KIND, P_DEFECT_H, P_DEFECT_PHI, P_DEFECT_ANGLE = 14, 15, 16, 17
P_R_INNER, P_R_OUTER, P_BALL_D, P_DT = 18, 19, 20, 21
# Reciprocals, so the time step multiplies instead of divides.
P_INV_MASS, P_INV_INERTIA, P_INV_BALL_D, P_PI_OVER_PHI = 22, 23, 24, 25
N_PARAMS = 26

STATE_X, STATE_Y, STATE_VX, STATE_VY, STATE_CAGE, STATE_W_CAGE, STATE_SPIN, STATE_SHAFT = range(8)
N_STATE = 8

# Per-sample auxiliary output.
AUX_FX, AUX_FY, AUX_W_CAGE, AUX_CAGE, AUX_SHAFT, AUX_SPIN, AUX_LOADED, AUX_X, AUX_Y = range(9)
N_AUX = 9

TWO_PI = 2.0 * math.pi


@njit(cache=True, nogil=True, error_model='numpy', fastmath={'contract'})
def traction_coefficient(slip_speed: float, mu_max: float, slope: float) -> float:
    """Traction coefficient mu(dv) of the oil film, signed like ``slip_speed``.

    A smooth, continuous form of eq. 34 (Gupta-type): with u = slope dv / mu_max,
    ``mu = mu_max u / sqrt(1 + u^2)`` has the printed initial slope (0.4 s/m once the 0.04
    misprint is fixed) and the printed limit 0.02, without eq. 34's jump at 0.05 m/s. (The
    algebraic sigmoid rather than tanh: the same shape, and a square root is cheaper in the
    time step.)
    """
    u = slope * slip_speed / mu_max
    return mu_max * u / math.sqrt(1.0 + u * u)


@njit(cache=True, nogil=True, inline='always', error_model='numpy', fastmath={'contract'})
def _wrap(angle):
    """Angle in [0, 2 pi)."""
    a = angle - TWO_PI * math.floor(angle / TWO_PI)
    return a if a < TWO_PI else 0.0


@njit(cache=True, nogil=True, inline='always', error_model='numpy', fastmath={'contract'})
def _rotate(c0, s0, e):
    """Cos and sin of (a + e) from those of a, for the small stage increments e of RK4."""
    if abs(e) < 1e-2:
        e2 = e * e
        ce = 1.0 - e2 * (0.5 - e2 * (1.0 / 24.0 - e2 / 720.0))
        se = e * (1.0 - e2 * (1.0 / 6.0 - e2 * (1.0 / 120.0 - e2 / 5040.0)))
    else:
        ce = math.cos(e)
        se = math.sin(e)
    return c0 * ce - s0 * se, s0 * ce + c0 * se


@njit(cache=True, nogil=True, inline='always', error_model='numpy', fastmath={'contract'})
def derivatives(p, cos_offset, sin_offset, x, y, vx, vy, cage, c_cage, s_cage, w_cage, spin,
                shaft):
    """Right-hand side of eq. 36-37 and of the cage equation.

    ``c_cage``, ``s_cage`` are cos and sin of ``cage`` (computed once per step by the caller).

    Returns (ax, ay, dw_cage, w_spin, fx, fy, n_loaded): accelerations, the cage's angular
    acceleration, the ball spin speed, the total contact force on the shaft and the number
    of loaded balls.
    """
    z = cos_offset.shape[0]
    k_z = p[P_K]
    clearance = p[P_CLEARANCE]
    w_shaft = p[P_SHAFT_SPEED]
    r_m = p[P_PITCH_RADIUS]
    # Slip speed at both contacts (eq. 30-32 with the spin in quasi-static balance).
    slip = r_m * (p[P_W_NO_SLIP] - w_cage)
    mu = traction_coefficient(slip, p[P_MU_MAX], p[P_MU_SLOPE])      # eq. 34

    # The defect is narrower than the ball spacing, so at most one ball is inside it: find
    # that ball and its additional displacement H_f (eq. 7-10) once, outside the ball loop.
    kind = int(p[P_DEFECT_KIND])
    i_def = -1
    h_f = 0.0
    if kind == 1 or kind == 2:
        # Angle of ball 0 past the defect's leading edge (outer race: fixed defect; inner
        # race: the defect turns with the shaft); ball i is 2 pi i / z further on.
        if kind == 1:
            rel = cage - p[P_DEFECT_ANGLE]
        else:
            rel = cage - shaft - p[P_DEFECT_ANGLE]
        turns = math.floor(rel * z * (1.0 / TWO_PI))   # whole ball spacings passed
        into = rel - turns * (TWO_PI / z)               # smallest angle past the edge
        if into <= p[P_DEFECT_PHI]:
            i_def = int((-turns) % z)
            h_f = p[P_DEFECT_H] * math.sin(p[P_PI_OVER_PHI] * into)
    elif kind == 3:
        # Ball 0 carries the defect; it faces the outer race at spin angle `angle` and the
        # inner race half a spin turn later.
        phi_q = p[P_DEFECT_PHI]
        spin_out = _wrap(spin - p[P_DEFECT_ANGLE])
        spin_in = _wrap(spin - p[P_DEFECT_ANGLE] - math.pi)
        if spin_out <= phi_q:
            i_def = 0
            h_f = p[P_DEFECT_H] * math.sin(p[P_PI_OVER_PHI] * spin_out)
        elif spin_in <= phi_q:
            i_def = 0
            h_f = p[P_DEFECT_H] * math.sin(p[P_PI_OVER_PHI] * spin_in)

    # Work in the cage frame: with u = x sin(theta_c) + y cos(theta_c) and
    # w = x cos(theta_c) - y sin(theta_c), ball i's compression x sin(theta_i) + y cos(theta_i)
    # of eq. 4 is u cos(a_i) + w sin(a_i), a_i = 2 pi i / z (eq. 5).
    u = x * s_cage + y * c_cage
    w = x * c_cage - y * s_cage
    f_u = 0.0
    f_w = 0.0
    q_sum = 0.0
    n_loaded = 0
    for i in range(z):
        delta = u * cos_offset[i] + w * sin_offset[i] - clearance     # eq. 4
        if i == i_def:
            delta -= h_f                                             # eq. 11
        if delta > 0.0:                                              # eq. 38
            q = k_z * delta * math.sqrt(delta)                       # eq. 1, 28
            f_u += q * cos_offset[i]
            f_w += q * sin_offset[i]
            q_sum += q
            n_loaded += 1
    # Back to the fixed frame: sum_i q_i (sin theta_i, cos theta_i).
    fx = s_cage * f_u + c_cage * f_w
    fy = c_cage * f_u - s_cage * f_w
    # Traction mu q_i on the inner race opposes the balls' drive (eq. 35): along -t_i, with
    # t_i = (cos theta_i, -sin theta_i) the direction of increasing theta.
    ftx = -mu * fy
    fty = mu * fx
    inv_mass = p[P_INV_MASS]
    damping = p[P_DAMPING]
    ax = (p[P_LOAD_X] - damping * vx - fx + ftx) * inv_mass          # eq. 36
    ay = (p[P_LOAD_Y] - damping * vy - fy + fty) * inv_mass          # eq. 37
    drag = p[P_DRAG_LIN] * w_cage + p[P_DRAG_QUAD] * w_cage * abs(w_cage)
    dw_cage = (2.0 * r_m * mu * q_sum - drag) * p[P_INV_INERTIA]
    w_spin = ((w_shaft - w_cage) * p[P_R_INNER] + w_cage * p[P_R_OUTER]) * p[P_INV_BALL_D]
    return ax, ay, dw_cage, w_spin, fx, fy, n_loaded


@njit(cache=True, nogil=True, inline='always', error_model='numpy', fastmath={'contract'})
def _sos_step(sos, zi, axis, value):
    """One sample through cascaded biquads (transposed direct form II), state in ``zi``."""
    for j in range(sos.shape[0]):
        out = sos[j, 0] * value + zi[axis, j, 0]
        zi[axis, j, 0] = sos[j, 1] * value - sos[j, 4] * out + zi[axis, j, 1]
        zi[axis, j, 1] = sos[j, 2] * value - sos[j, 5] * out
        value = out
    return value


@njit(cache=True, nogil=True, error_model='numpy', fastmath={'contract'})
def integrate(state, p, cos_offset, sin_offset, n_samples, substeps, accel_out, aux_out,
              aa_sos, aa_state):
    """Advance ``state`` in place by ``n_samples`` output samples of ``substeps`` RK4 steps.

    ``accel_out[k]`` receives (ax, ay) at sample k's instant, passed through the anti-aliasing
    low-pass ``aa_sos`` (second-order sections, a0 = 1) that runs at the step rate (state
    ``aa_state[axis, section, 2]``, kept between calls), and ``aux_out[k]`` the contact force,
    cage speed and angles there. The step is ``p[P_DT]``; the shaft angle advances exactly
    ``w_s dt`` per step.
    """
    dt = p[P_DT]
    half = 0.5 * dt
    w_shaft = p[P_SHAFT_SPEED]
    x, y, vx, vy = state[0], state[1], state[2], state[3]
    cage, w_cage, spin, shaft = state[4], state[5], state[6], state[7]
    for k in range(n_samples):
        # One sin/cos per sample; within it, the stage angles differ from `cage0` by less
        # than w_c / sample_rate, where the series of _rotate is exact to rounding.
        cage0 = cage
        c0 = math.cos(cage)
        s0 = math.sin(cage)
        for s in range(substeps):
            c1, s1_ = _rotate(c0, s0, cage - cage0)
            a1x, a1y, d1w, s1, fx, fy, nl = derivatives(
                p, cos_offset, sin_offset, x, y, vx, vy, cage, c1, s1_, w_cage, spin, shaft)
            # Anti-aliasing: the acceleration at every step goes through the low-pass, as in
            # a data-acquisition front end; only every `substeps`-th output is kept.
            fxa = _sos_step(aa_sos, aa_state, 0, a1x)
            fya = _sos_step(aa_sos, aa_state, 1, a1y)
            if s == 0:
                accel_out[k, 0] = fxa
                accel_out[k, 1] = fya
                aux_out[k, AUX_FX] = fx
                aux_out[k, AUX_FY] = fy
                aux_out[k, AUX_W_CAGE] = w_cage
                aux_out[k, AUX_CAGE] = cage
                aux_out[k, AUX_SHAFT] = shaft
                aux_out[k, AUX_SPIN] = spin
                aux_out[k, AUX_LOADED] = nl
                aux_out[k, AUX_X] = x
                aux_out[k, AUX_Y] = y
            sh = shaft + w_shaft * half
            e = half * w_cage
            c2, s2_ = _rotate(c0, s0, cage - cage0 + e)
            a2x, a2y, d2w, s2, _, _, _ = derivatives(
                p, cos_offset, sin_offset, x + half * vx, y + half * vy, vx + half * a1x,
                vy + half * a1y, cage + e, c2, s2_, w_cage + half * d1w, spin + half * s1, sh)
            e = half * (w_cage + half * d1w)
            c3, s3_ = _rotate(c0, s0, cage - cage0 + e)
            a3x, a3y, d3w, s3, _, _, _ = derivatives(
                p, cos_offset, sin_offset, x + half * (vx + half * a1x),
                y + half * (vy + half * a1y), vx + half * a2x, vy + half * a2y,
                cage + e, c3, s3_, w_cage + half * d2w, spin + half * s2, sh)
            sh = shaft + w_shaft * dt
            e = dt * (w_cage + half * d2w)
            c4, s4_ = _rotate(c0, s0, cage - cage0 + e)
            a4x, a4y, d4w, s4, _, _, _ = derivatives(
                p, cos_offset, sin_offset, x + dt * (vx + half * a2x),
                y + dt * (vy + half * a2y), vx + dt * a3x, vy + dt * a3y,
                cage + e, c4, s4_, w_cage + dt * d3w, spin + dt * s3, sh)
            sixth = dt / 6.0
            x += sixth * (vx + 2.0 * (vx + half * a1x) + 2.0 * (vx + half * a2x)
                          + (vx + dt * a3x))
            y += sixth * (vy + 2.0 * (vy + half * a1y) + 2.0 * (vy + half * a2y)
                          + (vy + dt * a3y))
            vx += sixth * (a1x + 2.0 * a2x + 2.0 * a3x + a4x)
            vy += sixth * (a1y + 2.0 * a2y + 2.0 * a3y + a4y)
            cage += sixth * (w_cage + 2.0 * (w_cage + half * d1w) + 2.0 * (w_cage + half * d2w)
                             + (w_cage + dt * d3w))
            w_cage += sixth * (d1w + 2.0 * d2w + 2.0 * d3w + d4w)
            spin += sixth * (s1 + 2.0 * s2 + 2.0 * s3 + s4)
            shaft = sh
        # Keep the angles small so float resolution does not degrade over long runs; the
        # physics depends on each angle only modulo 2 pi (inner defect: cage - shaft).
        if cage > 1e4:
            cage -= TWO_PI * math.floor(cage / TWO_PI)
        if shaft > 1e4:
            shaft -= TWO_PI * math.floor(shaft / TWO_PI)
        if spin > 1e4:
            spin -= TWO_PI * math.floor(spin / TWO_PI)
    state[0], state[1], state[2], state[3] = x, y, vx, vy
    state[4], state[5], state[6], state[7] = cage, w_cage, spin, shaft


def new_state() -> np.ndarray:
    """Return a zeroed state vector."""
    return np.zeros(N_STATE)
