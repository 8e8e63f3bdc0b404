# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Real-time factor of the bearing model, on one core or on N threads.

RTF = simulated seconds per wall-clock second for ``BearingSimulator.step`` (integrator,
random inputs and sensor path), best of several 1-second runs after compilation, pinned to one
core. The figure the README quotes is the default SKF 6205 outer-race case at the reference
step (9 RK4 steps per 12 kHz sample, dt = 9.26 us <= the paper's 1e-5 s). Targets (issue 15):
>= 60x per core (32 bearings in real time next to their analyzers on a 2-core host) and
~70-100x for the dataset generator (one hour of 12 kHz data in 40 s on 2 workers).

``--threads N`` instead steps N simulators (outer race, different seeds) on N threads of one
process, in batches of ``--batch`` samples (1200: the node's 0.1 s), as a fleet does, and
prints their aggregate RTF next to one thread's (the kernel and the random inputs run without
the GIL, so N threads on N cores should come close to N times one). Not pinned: on a shared VM
the other tenants' load shows in these figures, so run it more than once.

    .venv/bin/python bench/bench_model.py [--repeat N]
    .venv/bin/python bench/bench_model.py --threads 2 [--seconds 10] [--batch 1200]
"""

import argparse
from concurrent.futures import ThreadPoolExecutor
import os
import sys
import threading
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


def threaded_rtf(n_threads: int, seconds: float, batch: int) -> tuple[float, list[float]]:
    """Aggregate RTF of ``n_threads`` simulators stepped on as many threads, and each one's.

    Every thread steps its own simulator ``seconds`` of model time in ``batch``-sample calls;
    they start together (a barrier) and the aggregate is their total model time over the wall
    time until the last one is done.
    """
    sims = [BearingSimulator({'defect.location': 'outer', 'seed': i}) for i in range(n_threads)]
    for sim in sims:
        sim.step(batch)                              # compile (cached) and settle
    calls = max(1, int(round(seconds * sims[0].sample_rate / batch)))
    start = threading.Barrier(n_threads)

    def work(sim: BearingSimulator) -> float:
        start.wait()
        t0 = time.perf_counter()
        for _ in range(calls):
            sim.step(batch)
        return time.perf_counter() - t0

    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=n_threads) as pool:
        walls = list(pool.map(work, sims))
    wall = time.perf_counter() - t0
    simulated = calls * batch / sims[0].sample_rate
    return n_threads * simulated / wall, [simulated / w for w in walls]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=15)
    parser.add_argument('--threads', type=int, default=0,
                        help='step N simulators on N threads and print the aggregate RTF')
    parser.add_argument('--seconds', type=float, default=10.0,
                        help='model time per thread with --threads (default 10 s)')
    parser.add_argument('--batch', type=int, default=1200,
                        help='samples per step call with --threads (default 1200)')
    args = parser.parse_args()
    if args.threads > 0:
        print(f'machine: {describe()} (not pinned)')
        one, _ = threaded_rtf(1, args.seconds, args.batch)
        print(f'{"1 thread":12s} RTF {one:6.1f}x')
        if args.threads > 1:
            agg, each = threaded_rtf(args.threads, args.seconds, args.batch)
            per = ', '.join(f'{r:.1f}x' for r in each)
            print(f'{f"{args.threads} threads":12s} RTF {agg:6.1f}x aggregate '
                  f'({agg / one:.2f} x one thread; each {per})')
        return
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
