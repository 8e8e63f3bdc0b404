# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bearing-sim reproduce``: the model paper's Figs. 10-22 from our model, and a comparison.

Each case runs the model (no DDS) for a few seconds of signal; the spectrum is the amplitude
spectrum of accel_y (Hann window, zero-padded for the peak frequency), as the paper plots it.
Peak frequencies and amplitudes are measured, never assumed; REPRODUCTION.md states where we
agree with the paper and where we do not.
"""

from __future__ import annotations

from collections.abc import Callable
import os

import numpy as np

SIZES_MM = (0.1778, 0.3556, 0.5334)
LOADS_N = (450.0, 500.0, 800.0)
SPEEDS_RPM = (1750.0, 1772.0, 1797.0)
PAPER_BPFI_HZ = 158.1
PAPER_BPFO_HZ = 104.4
PAPER_TABLE2 = {'shaft': 29.17, 'inner': 157.94, 'outer': 104.56}


def case_params(location: str, size_mm: float = 0.1778, load: float = 450.0,
                rpm: float = 1750.0) -> dict:
    """Model parameters of one case (depth = width, as the paper's sizes)."""
    p = {'defect.location': location, 'radial_load': load, 'shaft_speed_rpm': rpm}
    if location != 'none':
        p.update({'defect.width': size_mm * 1e-3, 'defect.depth': size_mm * 1e-3})
    return p


def run_case(params: dict, seconds: float) -> dict:
    """Simulate one case; return signal, spectrum and the measured lines."""
    from .model import BearingSimulator
    from .plots import amplitude_spectrum

    sim = BearingSimulator(params)
    fs = sim.sample_rate
    x = sim.step(int(seconds * fs))[:, 1]
    freqs, amp = amplitude_spectrum(x, fs, pad_to=1 << 18)
    f = sim.frequencies()
    out = {'params': params, 'x': x, 'fs': fs, 'freqs': freqs, 'amp': amp, 'shaft_hz':
           sim.shaft_hz, 'geometry': sim.geometry, 'cage_slip': sim.cage_slip,
           'expected': {'outer': f.bpfo, 'inner': f.bpfi, 'shaft': f.shaft}}
    for name, f0 in (('outer', f.bpfo), ('inner', f.bpfi), ('shaft', f.shaft)):
        for k in (1, 2):
            near = (freqs > k * f0 * 0.99) & (freqs < k * f0 * 1.01)
            i = np.flatnonzero(near)[np.argmax(amp[near])]
            out[f'{name}{k}_hz'], out[f'{name}{k}_amp'] = float(freqs[i]), float(amp[i])
    return out


FIGURES = [
    ('fig10_healthy', 'Fig. 10: healthy, 1750 rpm, 450 N', [('none', {})]),
    ('fig12_inner', 'Fig. 12: inner race, 0.1778 mm, 1750 rpm, 450 N', [('inner', {})]),
    ('fig14_outer', 'Fig. 14: outer race, 0.1778 mm, 1750 rpm, 450 N', [('outer', {})]),
    ('fig16_size_0.3556', 'Fig. 16: defect 0.3556 mm', [('inner', {'size_mm': 0.3556}),
                                                         ('outer', {'size_mm': 0.3556})]),
    ('fig17_size_0.5334', 'Fig. 17: defect 0.5334 mm', [('inner', {'size_mm': 0.5334}),
                                                         ('outer', {'size_mm': 0.5334})]),
    ('fig18_load_500', 'Fig. 18: load 500 N', [('inner', {'load': 500.0}),
                                                ('outer', {'load': 500.0})]),
    ('fig19_load_800', 'Fig. 19: load 800 N', [('inner', {'load': 800.0}),
                                                ('outer', {'load': 800.0})]),
    ('fig20_speed_1772', 'Fig. 20: 1772 rpm', [('inner', {'rpm': 1772.0}),
                                                ('outer', {'rpm': 1772.0})]),
    ('fig21_speed_1797', 'Fig. 21: 1797 rpm', [('inner', {'rpm': 1797.0}),
                                                ('outer', {'rpm': 1797.0})]),
    ('fig22_compound', 'Fig. 22: 800 N and 1797 rpm', [('inner', {'load': 800.0, 'rpm': 1797.0}),
                                                        ('outer', {'load': 800.0,
                                                                   'rpm': 1797.0})]),
]


def _key(location: str, kw: dict) -> tuple:
    return (location, kw.get('size_mm', 0.1778), kw.get('load', 450.0), kw.get('rpm', 1750.0))


def _figure(path: str, title: str, cases: list[dict]) -> None:
    from .plots import _pyplot, spectrum_panel, waveform_panel
    plt = _pyplot()
    fig, axes = plt.subplots(len(cases), 2, figsize=(12, 3.6 * len(cases)),
                             constrained_layout=True, squeeze=False)
    for row, c in zip(axes, cases, strict=True):
        loc = c['params']['defect.location']
        label = {'none': 'healthy', 'inner': 'inner race', 'outer': 'outer race'}[loc]
        waveform_panel(row[0], c['x'][:int(0.1 * c['fs'])], c['fs'],
                       f'{title} — {label}: time waveform')
        modes = {'none': (), 'inner': ('inner race',), 'outer': ('outer race',)}[loc]
        spectrum_panel(row[1], c['freqs'], c['amp'], c['shaft_hz'], c['geometry'],
                       f'{label}: spectrum (FFT of accel_y)', 'amplitude [m/s²]',
                       harmonics=2, max_hz=400.0, modes=modes)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _trend(values: list[float]) -> str:
    if all(b > a for a, b in zip(values, values[1:], strict=False)):
        return 'increases'
    if all(b < a for a, b in zip(values, values[1:], strict=False)):
        return 'decreases'
    return 'not monotonic'


def reproduce(out_dir: str, seconds: float = 4.0,
              progress: Callable[[float], None] | None = None) -> str:
    """Run every case, write the PNGs and ``REPRODUCTION.md``; return the markdown path."""
    os.makedirs(out_dir, exist_ok=True)
    wanted = {}
    for _, _, cases in FIGURES:
        for loc, kw in cases:
            wanted[_key(loc, kw)] = (loc, kw)
    for loc in ('inner', 'outer'):
        for size in SIZES_MM:
            wanted.setdefault(_key(loc, {'size_mm': size}), (loc, {'size_mm': size}))
    results = {}
    for n, (key, (loc, kw)) in enumerate(wanted.items()):
        results[key] = run_case(case_params(loc, **kw), seconds)
        if progress is not None:
            progress((n + 1) / (len(wanted) + len(FIGURES)))
    pngs = []
    for n, (name, title, cases) in enumerate(FIGURES):
        path = os.path.join(out_dir, f'{name}.png')
        _figure(path, title, [results[_key(loc, kw)] for loc, kw in cases])
        pngs.append(path)
        if progress is not None:
            progress((len(wanted) + n + 1) / (len(wanted) + len(FIGURES)))
    md = os.path.join(out_dir, 'REPRODUCTION.md')
    with open(md, 'w', encoding='utf-8') as fh:
        fh.write(report(results, seconds, [os.path.basename(p) for p in pngs]))
    return md


def report(results: dict, seconds: float, pngs: list[str]) -> str:
    """Markdown comparison of our measured lines and trends with the paper's."""
    r = results
    base_i, base_o = r[_key('inner', {})], r[_key('outer', {})]
    healthy = r[_key('none', {})]
    lines = [
        '# Reproduction of the model paper (Figs. 10-22, Table 2)', '',
        f'Generated by `bearing-sim reproduce`: {seconds:g} s of accel_y per case at '
        f'{base_o["fs"]} Hz, amplitude spectrum (Hann, zero-padded to 2^18 points, '
        f'{base_o["fs"] / (1 << 18):.3f} Hz bins), peak searched within ±1 % of the kinematic '
        'line. Figures: ' + ', '.join(f'`{p}`' for p in pngs) + '.', '',
        '## Characteristic frequencies (1750 rpm, 450 N, 0.1778 mm)', '',
        '| line | paper Table 2 (theory) | paper simulated | ours (kinematic, with slip) '
        '| ours (spectrum peak) |', '|---|---|---|---|---|',
        f'| f_s | {PAPER_TABLE2["shaft"]} | 28.23 (healthy, Fig. 10) | '
        f'{healthy["expected"]["shaft"]:.2f} | {healthy["shaft1_hz"]:.2f} (healthy) |',
        f'| BPFI | {PAPER_TABLE2["inner"]} | {PAPER_BPFI_HZ} (Fig. 12) | '
        f'{base_i["expected"]["inner"]:.2f} | {base_i["inner1_hz"]:.2f} |',
        f'| BPFO | {PAPER_TABLE2["outer"]} | {PAPER_BPFO_HZ} (Fig. 14) | '
        f'{base_o["expected"]["outer"]:.2f} | {base_o["outer1_hz"]:.2f} |', '',
        f'Cage slip at this point: {base_o["cage_slip"] * 100:.3f} %. The paper\'s healthy '
        'spectrum shows the shaft line at 28.23 Hz, 3 % below 1750 rpm. Our shaft runs at '
        'exactly the set speed; the model has no rotor unbalance, so the healthy spectrum has '
        'no real line at f_s and the "peak" listed is the largest bin within ±1 % of it.', '',
        '## Trends (amplitude of the line in the spectrum, m/s²)', '',
        '| effect | case | BPFI 1× | BPFI 2× | BPFO 1× | BPFO 2× | cage slip % |',
        '|---|---|---|---|---|---|---|']

    def row(effect, label, kw):
        i, o = r[_key('inner', kw)], r[_key('outer', kw)]
        return (f'| {effect} | {label} | {i["inner1_amp"]:.4g} | {i["inner2_amp"]:.4g} | '
                f'{o["outer1_amp"]:.4g} | {o["outer2_amp"]:.4g} | {o["cage_slip"] * 100:.3f} |')
    for s in SIZES_MM:
        lines.append(row('defect size', f'{s} mm', {'size_mm': s}))
    for w in LOADS_N:
        lines.append(row('load', f'{w:g} N', {'load': w}))
    for n in SPEEDS_RPM:
        lines.append(row('speed', f'{n:g} rpm', {'rpm': n}))
    lines.append(row('compound', '800 N, 1797 rpm', {'load': 800.0, 'rpm': 1797.0}))

    def amps(loc, line, kws):
        return [r[_key(loc, kw)][line] for kw in kws]
    sizes = [{'size_mm': s} for s in SIZES_MM]
    loads = [{'load': w} for w in LOADS_N]
    speeds = [{'rpm': n} for n in SPEEDS_RPM]
    o_size = _trend(amps('outer', 'outer1_amp', sizes))
    i_size = _trend(amps('inner', 'inner1_amp', sizes))
    i1_load = _trend(amps('inner', 'inner1_amp', loads))
    i2_load = _trend(amps('inner', 'inner2_amp', loads))
    o1_load = _trend(amps('outer', 'outer1_amp', loads))
    slip_load = _trend(amps('outer', 'cage_slip', loads))
    slip_speed = _trend(amps('outer', 'cage_slip', speeds))
    slip_heavy = r[_key('outer', {'load': 800.0, 'rpm': 1797.0})]['cage_slip']
    slip_light = r[_key('outer', {'rpm': 1797.0})]['cage_slip']
    freq_err = max(abs(r[_key(loc, kw)][f'{loc}1_hz'] / r[_key(loc, kw)]['expected'][loc] - 1)
                   for loc in ('inner', 'outer') for kw in speeds)

    def verdict(ours, paper):
        return 'agrees' if ours == paper else '**differs**'
    lines += [
        '', '## Paper statements vs ours', '',
        '| paper says | ours | |', '|---|---|---|',
        f'| BPFO amplitude increases with defect size (Figs. 14, 16, 17) | {o_size} | '
        f'{verdict(o_size, "increases")} |',
        f'| BPFI amplitude decreases with defect size | {i_size} | '
        f'{verdict(i_size, "decreases")} |',
        f'| inner race: 1× amplitude decreases with load (Figs. 18a, 19a) | {i1_load} | '
        f'{verdict(i1_load, "decreases")} |',
        f'| inner race: 2× amplitude increases with load | {i2_load} | '
        f'{verdict(i2_load, "increases")} |',
        f'| outer race: 1× amplitude increases with load | {o1_load} | '
        f'{verdict(o1_load, "increases")} |',
        f'| characteristic lines follow the speed, small error to theory (Figs. 20, 21) | '
        f'largest relative error {freq_err * 100:.2f} % (BPFI/BPFO at 1750-1797 rpm, vs '
        f'kinematic with slip) | {"agrees" if freq_err < 0.005 else "**differs**"} |',
        f'| skidding is lower under heavy load (Figs. 18-19, conclusions) | cage slip vs '
        f'load at 1750 rpm {slip_load} | {verdict(slip_load, "decreases")} |',
        f'| high speed + heavy load skids less than high speed + light load (Fig. 22) | '
        f'1797 rpm: {slip_heavy * 100:.3f} % at 800 N vs {slip_light * 100:.3f} % at 450 N | '
        f'{"agrees" if slip_heavy < slip_light else "**differs**"} |',
        f'| (speed effect on slip, not quantified by the paper) | cage slip vs speed at 450 N '
        f'{slip_speed} | - |', '',
        'The paper gives its trends from spectra plots only (no amplitudes in numbers), so the '
        'comparison is of directions. Known departure (docs/MODEL.md): our BPFI amplitude '
        'grows with the defect size like the outer race; the paper reports it falling, and '
        'the model has no mechanism we could point to for that.', '']
    return '\n'.join(lines)
