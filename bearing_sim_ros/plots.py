# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Figures: time waveform, envelope spectrum with fault-frequency harmonics, alarm timeline.

Matplotlib with the non-interactive Agg backend (works headless); no rclpy.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bearing_sim_ros.model.geometry import BearingGeometry

LEVEL_VALUE = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': -1, 'none': -1}
MODE_COLOURS = {'outer race': 'tab:red', 'inner race': 'tab:blue', 'ball': 'tab:green',
                'cage': 'tab:purple'}


def fault_markers(geometry: BearingGeometry, shaft_hz: float) -> dict[str, float]:
    """Fundamental envelope line of each fault mode, Hz (ball: 2 x BSF)."""
    f = geometry.frequencies(shaft_hz)
    return {'outer race': f.bpfo, 'inner race': f.bpfi, 'ball': f.ball_defect, 'cage': f.ftf}


def demo_figure(path: str, waveform: np.ndarray, sample_rate: float, spectrum_hz: np.ndarray,
                spectrum_amp: np.ndarray, shaft_hz: float | None, geometry: BearingGeometry,
                timeline: Sequence[tuple[float, str, str]], title: str,
                end_s: float | None = None, harmonics: int = 3, max_hz: float = 600.0) -> str:
    """Write the three-panel figure to ``path`` (PNG) and return the path.

    Parameters
    ----------
    waveform : ndarray (N,)
        Acceleration, m/s^2, the most recent samples.
    spectrum_hz, spectrum_amp : ndarray
        Envelope spectrum to draw (as published on vibration/envelope_spectrum).
    shaft_hz : float or None
        Shaft frequency for the fault-line markers (none drawn if unknown).
    timeline : sequence of (t_seconds, mode_label, level_text)
        Alarm transitions.
    end_s : float, optional
        End of the timeline (default: 1 s after the last transition).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(10, 9), constrained_layout=True)
    ax = axes[0]
    t = np.arange(waveform.size) / sample_rate
    ax.plot(t * 1e3, waveform, lw=0.6, color='k')
    ax.set(xlabel='time [ms]', ylabel='accel_y [m/s²]', title=f'{title}: time waveform')

    ax = axes[1]
    keep = (spectrum_hz <= max_hz) & (spectrum_hz >= 2.0)     # no DC
    ax.plot(spectrum_hz[keep], spectrum_amp[keep], lw=0.8, color='k')
    if shaft_hz:
        for mode, f0 in fault_markers(geometry, shaft_hz).items():
            for k in range(1, harmonics + 1):
                if k * f0 <= max_hz:
                    ax.axvline(k * f0, color=MODE_COLOURS[mode], ls='--', lw=0.8, alpha=0.7,
                               label=f'{mode} ({f0:.1f} Hz)' if k == 1 else None)
        ax.legend(loc='upper right', fontsize=8)
    ax.set(xlabel='frequency [Hz]', ylabel='squared envelope',
           title='envelope spectrum (latest window) with fault-frequency harmonics')

    ax = axes[2]
    end = end_s if end_s is not None else max([r[0] for r in timeline], default=0.0) + 1.0
    for mode, colour in MODE_COLOURS.items():
        rows = [(ts, LEVEL_VALUE.get(level, -1)) for ts, m, level in timeline if m == mode]
        if not rows:
            continue
        times = [r[0] for r in rows] + [end]
        levels = [r[1] for r in rows] + [rows[-1][1]]
        ax.step(times, levels, where='post', color=colour, label=mode, lw=1.5)
    ax.set_yticks([-1, 0, 1, 2], ['STALE', 'OK', 'WARN', 'ERROR'])
    ax.set(xlabel='time since start [s]', title='alarm levels')
    ax.legend(loc='upper left', fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
