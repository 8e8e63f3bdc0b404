# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Sensor path: from the model's acceleration to what a housing accelerometer reads.

``a_sensor = a_model + g * resonance(a_model) + noise``: the direct path, a second-order
band-pass standing for the housing resonance that defect impacts excite (the band envelope
analysis demodulates), and white measurement noise from a seeded generator. Filter and
generator state carry across calls, so batches join seamlessly.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal


def resonance_coefficients(frequency: float, damping: float, sample_rate: float):
    """Digital second-order band-pass with unit gain at ``frequency`` Hz.

    ``H(s) = 2 zeta w_n s / (s^2 + 2 zeta w_n s + w_n^2)`` mapped by the bilinear transform
    with the resonance pre-warped, so the peak stays at ``frequency`` (must be below Nyquist).

    Returns
    -------
    (b, a) : ndarray
        Numerator and denominator for :func:`scipy.signal.lfilter`.
    """
    nyquist = 0.5 * sample_rate
    if not 0.0 < frequency < nyquist:
        raise ValueError(f'sensor.resonance_hz: {frequency:g} Hz must lie in (0, {nyquist:g}) '
                         f'Hz (below Nyquist of sample_rate {sample_rate:g} Hz)')
    w_n = 2.0 * sample_rate * math.tan(math.pi * frequency / sample_rate)   # pre-warped
    b, a = signal.bilinear([2.0 * damping * w_n, 0.0], [1.0, 2.0 * damping * w_n, w_n * w_n],
                           fs=sample_rate)
    return np.asarray(b, float), np.asarray(a, float)


class SensorPath:
    """Stateful resonance + noise stage for a 2-axis accelerometer."""

    def __init__(self, sample_rate: float, frequency: float, damping: float, gain: float,
                 noise_std: float, seed: int):
        self.sample_rate = sample_rate
        self._rng = np.random.Generator(np.random.PCG64(seed))
        self._zi = np.zeros((2, 2))
        self.configure(frequency, damping, gain, noise_std)

    def configure(self, frequency: float, damping: float, gain: float, noise_std: float):
        """Change resonance or noise; the filter state is kept (no restart transient)."""
        self._b, self._a = resonance_coefficients(frequency, damping, self.sample_rate)
        self.gain = gain
        self.noise_std = noise_std

    def prime(self, accel: np.ndarray) -> None:
        """Run the resonance over ``accel`` to set its state; draws no noise."""
        for axis in range(2):
            _, self._zi[axis] = signal.lfilter(self._b, self._a, accel[:, axis],
                                               zi=self._zi[axis])

    def apply(self, accel: np.ndarray) -> np.ndarray:
        """Return the sensor reading for model acceleration ``accel`` (N, 2), m/s^2."""
        out = accel.copy()
        if out.shape[0] == 0:
            return out          # lfilter would hand back a wrong state for empty input
        # The filter runs even at gain 0, so its state is current when the gain changes.
        for axis in range(2):
            res, self._zi[axis] = signal.lfilter(self._b, self._a, accel[:, axis],
                                                 zi=self._zi[axis])
            if self.gain != 0.0:
                out[:, axis] += self.gain * res
        # Draw noise even when its std is 0, so changing noise live never shifts the stream.
        noise = self._rng.standard_normal(accel.shape)
        if self.noise_std != 0.0:
            out += self.noise_std * noise
        return out
