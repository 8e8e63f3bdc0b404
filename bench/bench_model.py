# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Real-time factor of the bearing model on one core.

RTF = simulated seconds per wall-clock second for ``BearingSimulator.step`` (integrator +
sensor path), best of several 1-second runs after compilation. The figure the README quotes is
the default SKF 6205 outer-race case at the reference step (9 RK4 steps per 12 kHz sample,
dt = 9.26 us <= the paper's 1e-5 s); target >= 50x.

    .venv/bin/python bench/bench_model.py [--repeat N]
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

from machine import describe  # noqa: E402

from bearing_sim_ros.model import BearingSimulator  # noqa: E402

CASES = [
    ('outer race, reference step (README figure)', {'defect.location': 'outer'}),
    ('healthy', {'defect.location': 'none'}),
    ('inner race', {'defect.location': 'inner'}),
    ('ball', {'defect.location': 'ball'}),
    ('outer race, half step (18 substeps)', {'defect.location': 'outer', 'solver.substeps': 18}),
]


def rtf(params: dict, repeat: int) -> tuple[float, float]:
    """Best and median RTF over ``repeat`` one-second runs."""
    sim = BearingSimulator(params)
    sim.step(1200)                                   # compile (cached) and settle
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        sim.step(sim.sample_rate)
        times.append(time.perf_counter() - t0)
    times.sort()
    return 1.0 / times[0], 1.0 / times[len(times) // 2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=15)
    args = parser.parse_args()
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})   # one core
        pinned = 'pinned to one core'
    except (AttributeError, OSError):
        pinned = 'not pinned'
    print(f'machine: {describe()} ({pinned})')
    for name, params in CASES:
        best, median = rtf(params, args.repeat)
        print(f'{name:45s} RTF best {best:6.1f}x  median {median:6.1f}x')


if __name__ == '__main__':
    main()
