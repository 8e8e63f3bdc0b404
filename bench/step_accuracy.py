# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Accuracy and cost of the RK4 step (``solver.substeps``) against a run at 36 substeps.

For each case (outer race, inner race, healthy at 450 N; outer race at 2000 N; 1750 rpm,
seed 0) and ``solver.substeps`` in 3, 4, 6, 9 (the default), 18: 2 s of ``accel_y`` after a
0.1 s start, compared with the same case at 36 substeps over 0 .. 0.42 x sample_rate (the
anti-aliasing filter's pass band), as a relative RMS difference of the complex spectra:

- *as sampled*: the streams as published. Each step runs its own anti-aliasing filter (the
  elliptic low-pass is designed at the substep rate, ``model.simulator.anti_aliasing_sos``),
  so this includes the difference between two equally valid front-end filters (their pass-band
  ripple and phase), not only the integration's error;
- *integration*: each spectrum divided by its own filter's frequency response first, which
  leaves the difference of the integrated accelerations: the step's own error.

Also the band powers 0-1, 1-3, 3-5 kHz against the reference (dB) and the real-time factor of
``step`` at that step (best of 3 one-second runs; on a shared VM compare figures of one run).

    .venv/bin/python bench/step_accuracy.py [--seconds 2]
"""

import argparse
import os
import sys
import time

import numpy as np
from scipy import signal

sys.path.insert(0, os.path.dirname(__file__))

from machine import describe  # noqa: E402

from bearing_sim_ros.model import BearingSimulator  # noqa: E402
from bearing_sim_ros.model.simulator import ANTI_ALIAS_PASS, anti_aliasing_sos  # noqa: E402

CASES = [('outer race', {'defect.location': 'outer'}),
         ('inner race', {'defect.location': 'inner'}),
         ('healthy', {'defect.location': 'none'}),
         ('outer race, 2000 N', {'defect.location': 'outer', 'radial_load': 2000.0})]
SUBSTEPS = (3, 4, 6, 9, 18)
REFERENCE = 36
BANDS_HZ = ((0.0, 1000.0), (1000.0, 3000.0), (3000.0, 5000.0))


def spectrum(params: dict, substeps: int, seconds: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Return (frequencies, spectrum as sampled, spectrum with the filter divided out)."""
    sim = BearingSimulator({**params, 'solver.substeps': substeps, 'seed': 0})
    sim.step(sim.sample_rate // 10)
    x = sim.step(int(seconds * sim.sample_rate))[:, 1]
    f = np.fft.rfftfreq(x.size, 1.0 / sim.sample_rate)
    response = signal.sosfreqz(anti_aliasing_sos(sim.sample_rate, substeps), worN=f,
                               fs=sim.sample_rate * substeps)[1]
    spec = np.fft.rfft(x)
    return f, spec, spec / response


def rtf(params: dict, substeps: int) -> float:
    sim = BearingSimulator({**params, 'solver.substeps': substeps})
    sim.step(1200)
    best = float('inf')
    for _ in range(3):
        t0 = time.perf_counter()
        sim.step(sim.sample_rate)
        best = min(best, time.perf_counter() - t0)
    return 1.0 / best


def relative(a: np.ndarray, b: np.ndarray, band: np.ndarray) -> float:
    return float(np.sqrt(np.sum(np.abs(a - b)[band] ** 2) / np.sum(np.abs(b)[band] ** 2)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=2.0)
    args = parser.parse_args()
    print(describe())
    for name, params in CASES:
        f, ref, ref_int = spectrum(params, REFERENCE, args.seconds)
        band = f < ANTI_ALIAS_PASS * 2 * f[-1]
        print(f'\n{name}: against {REFERENCE} substeps, 0..{ANTI_ALIAS_PASS * 2 * f[-1]:.0f} Hz')
        print(f'{"substeps":>8} {"dt us":>6} {"as sampled":>11} {"integration":>12} '
              f'{"band power dB (0-1, 1-3, 3-5 kHz)":>34} {"x real time":>12}')
        for n in SUBSTEPS:
            _, spec, spec_int = spectrum(params, n, args.seconds)
            powers = [10 * np.log10(np.sum(np.abs(spec[(f >= lo) & (f < hi)]) ** 2)
                                    / np.sum(np.abs(ref[(f >= lo) & (f < hi)]) ** 2))
                      for lo, hi in BANDS_HZ]
            dt_us = 1e6 / (2 * f[-1] * n)
            print(f'{n:>8} {dt_us:>6.2f} {100 * relative(spec, ref, band):>10.2f}% '
                  f'{100 * relative(spec_int, ref_int, band):>11.2f}% '
                  f'{"  ".join(f"{p:+.3f}" for p in powers):>34} {rtf(params, n):>11.1f}x',
                  flush=True)


if __name__ == '__main__':
    main()
