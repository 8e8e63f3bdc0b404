# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The BearingSimulator table of docs/DSP.md: the analyzer on simulated defects and health.

At each operating point of ``test/test_dsp_simulator.py``: 6 s with a 0.1778 mm outer-race and
inner-race defect (first window at which the defect's mode reached ERROR, 1-based, and whether
any other mode left OK), then 60 s healthy (maximum fundamental SNR over all modes and windows,
WARN-candidate mode-windows, the longest run of consecutive candidates). Default analyzer
parameters, model defaults.

    .venv/bin/python bench/dsp_simulator.py
"""

import numpy as np

from bearing_sim_ros.dsp.detection import ERROR, OK
from bearing_sim_ros.dsp.frequencies import MODES
from bearing_sim_ros.dsp.streaming import analyse_record
from bearing_sim_ros.model import BearingSimulator

POINTS = [(1750.0, 450.0), (1797.0, 800.0), (1200.0, 450.0), (3000.0, 200.0),
          (1000.0, 2000.0), (2400.0, 450.0), (900.0, 200.0), (3000.0, 1500.0),
          (1200.0, 3000.0)]


def windows_of(location: str, rpm: float, load: float, seconds: float):
    sim = BearingSimulator({'shaft_speed_rpm': rpm, 'radial_load': load,
                            'defect.location': location})
    windows, _ = analyse_record(sim.step(int(seconds * sim.sample_rate)), sim.sample_rate,
                                sim.shaft_hz)
    return windows


def first_error(windows, mode: str) -> str:
    k = next((i for i, w in enumerate(windows) if w.levels[mode] == ERROR), None)
    others = any(w.levels[m] != OK for w in windows for m in MODES if m != mode)
    return ('never' if k is None else str(k + 1)) + (' (other mode alarmed)' if others else '')


def longest_run(flags: np.ndarray) -> int:
    best = 0
    for column in flags.T:
        run = 0
        for f in column:
            run = run + 1 if f else 0
            best = max(best, run)
    return best


def main() -> None:
    print('| rpm / N | outer: ERROR at window | inner: ERROR at window | healthy 60 s: max '
          'fundamental SNR | healthy WARN-candidate windows (of 476) | longest candidate run |')
    print('|---|---|---|---|---|---|')
    total = candidates = 0
    for rpm, load in POINTS:
        outer = first_error(windows_of('outer', rpm, load, 6.0), 'outer')
        inner = first_error(windows_of('inner', rpm, load, 6.0), 'inner')
        healthy = windows_of('none', rpm, load, 60.0)
        flags = np.array([[w.detections[m].level > OK for m in MODES] for w in healthy])
        snr = np.array([[w.detections[m].snr_db for m in MODES] for w in healthy])
        total += flags.size
        candidates += int(flags.sum())
        print(f'| {rpm:g} / {load:g} | {outer} | {inner} | {snr.max():.1f} dB | '
              f'{int(flags.sum())} | {longest_run(flags)} |')
    print(f'\nhealthy: {candidates} WARN-candidate mode-windows of {total}')


if __name__ == '__main__':
    main()
