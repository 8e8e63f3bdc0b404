# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The per-window shortcuts of issue 15 give the numbers of the code they replaced, to the bit.

Kept here as references: the floor's mask over numpy scalars, the harmonic-sum search one
harmonic at a time, the explaining-away through the sorted family, the ball band floor from
``numpy.cumsum`` and ``numpy.median``. Random spectra with strong bins, ties and NaN bins, on
axes of several layouts (``rfftfreq`` and ``arange x df``, read-only like the shared table).
"""

from dataclasses import fields, replace
import math

import numpy as np

from bearing_sim_ros.dsp import detection
from bearing_sim_ros.dsp.ball import MAIN_LOBE_BINS, band_energy
from bearing_sim_ros.dsp.detection import (
    DetectorConfig,
    HarmonicPeak,
    _decided,
    detect_mode,
    explain_by_family,
)
from bearing_sim_ros.dsp.frequencies import fault_lines
from bearing_sim_ros.model.geometry import SKF_6205


def median(vals):
    """Return the floors' median as computed before ``median_of_list`` (as ``numpy.median``)."""
    s = np.sort(vals)
    h = s.size // 2
    if s.size == 0 or math.isnan(s[-1]):
        return float('nan')
    return float(s[h]) if s.size % 2 else float((s[h - 1] + s[h]) / 2.0)


def reference_floor(freqs, amp, centre, exclude, halfwidth):
    df = freqs[1] - freqs[0]
    reach = max(halfwidth, exclude + 3 * df)
    i0 = max(0, int(math.floor((centre - reach - freqs[0]) / df)) - 1)
    i1 = min(freqs.size, int(math.ceil((centre + reach - freqs[0]) / df)) + 2)
    low = 1.5 * df
    vals = sorted(a for f, a in zip(freqs[i0:i1].tolist(), amp[i0:i1].tolist(), strict=True)
                  if exclude < abs(f - centre) <= reach and f > low)
    if len(vals) < 3 or any(math.isnan(v) for v in vals):
        return float('nan')
    h = len(vals) // 2
    return vals[h] if len(vals) % 2 else (vals[h - 1] + vals[h]) / 2.0


def reference_harmonic_sum(freqs, amp, grid, floors):
    score = np.zeros_like(grid)
    for k, fl in floors.items():
        if fl > 0 and math.isfinite(fl):
            score += np.minimum(np.interp(k * grid, freqs, amp) / fl, 1e6)
    return float(grid[int(np.argmax(score))])


def reference_explain(det, family_hz, by, df, cfg):
    if family_hz.size == 0:
        return det
    lines = det.peaks + det.sidebands
    if not lines:
        return _decided(det, cfg)
    fam = np.sort(family_hz)
    found = np.array([p.peak_hz for p in lines])
    j = np.searchsorted(fam, found)
    below = fam[np.clip(j - 1, 0, fam.size - 1)]
    above = fam[np.clip(j, 0, fam.size - 1)]
    with np.errstate(invalid='ignore'):
        near = np.minimum(np.abs(below - found), np.abs(above - found)) <= 1.5 * df
    hit = [bool(h) and not p.explained_by and math.isfinite(p.peak_hz)
           for p, h in zip(lines, near, strict=True)]
    if not any(hit):
        return _decided(det, cfg)
    marked = tuple(replace(p, explained_by=by) if h else p
                   for p, h in zip(lines, hit, strict=True))
    k = len(det.peaks)
    return _decided(replace(det, peaks=marked[:k], sidebands=marked[k:]), cfg)


def reference_band_floor(freqs, power, low_hz, high_hz, floor_halfwidth_hz):
    df = float(freqs[1] - freqs[0])
    i0 = max(1, int(math.ceil(low_hz / df - 1e-9)))
    i1 = min(power.size - 1, int(math.floor(high_hz / df + 1e-9)))
    width = i1 - i0 + 1
    half = max(int(round(floor_halfwidth_hz / df)), 4 * width)
    centre = 0.5 * (i0 + i1)
    starts = np.arange(max(1, int(centre - half)), min(power.size - width, int(centre + half)
                                                       - width + 1) + 1)
    starts = starts[(starts + width - 1 < i0 - MAIN_LOBE_BINS) | (starts > i1 + MAIN_LOBE_BINS)]
    if i1 < i0 or starts.size < 3:
        return float('nan')
    first = int(starts[0])
    cums = np.concatenate([[0.0], np.cumsum(power[first:int(starts[-1]) + width])])
    return median(cums[starts - first + width] - cums[starts - first])


def same(a, b):
    return repr(float(a)) == repr(float(b))


def spectra(count, seed=0):
    rng = np.random.default_rng(seed)
    for t in range(count):
        n = int(rng.choice([12000, 48000, 2400, 1001, 257]))
        rate = float(rng.choice([12000.0, 48000.0, 25600.0]))
        freqs = np.fft.rfftfreq(n, 1 / rate) if t % 2 else np.arange(n // 2 + 1) * (rate / n)
        amp = rng.exponential(size=freqs.size) * (1 + 50 * (rng.random(freqs.size) < 0.01))
        if t % 5 == 0:
            amp = np.round(amp, 1)                       # ties
        if t % 7 == 0:
            amp[rng.integers(0, freqs.size, 3)] = np.nan
        if t % 3 == 0:
            freqs.flags.writeable = False
        yield rng, freqs, amp


def test_floor_equals_the_numpy_scalar_mask():
    for rng, freqs, amp in spectra(300):
        for _ in range(5):
            centre = float(rng.uniform(0, freqs[-1]))
            exclude, halfwidth = float(rng.uniform(0, 5)), float(rng.choice([15.0, 3.0, 1.0]))
            assert same(detection._floor(freqs, amp, centre, exclude, halfwidth),
                        reference_floor(freqs, amp, centre, exclude, halfwidth))


def test_harmonic_sum_equals_one_harmonic_at_a_time():
    for rng, freqs, amp in spectra(200, seed=2):
        df = float(freqs[1] - freqs[0])
        f0 = float(rng.uniform(2 * df, freqs[-1] / 4))
        grid = np.arange(f0 - 0.02 * f0, f0 + 0.02 * f0 + 1e-12, 0.25 * df / 3)
        values = rng.choice([0.0, np.nan, 1.0, 2.5], 3) if rng.random() < 0.5 else \
            rng.uniform(0.5, 2, 3)
        floors = {k: float(v) for k, v in zip((1, 2, 3), values, strict=True)}
        assert same(detection._harmonic_sum_peak(freqs, amp, grid, floors),
                    reference_harmonic_sum(freqs, amp, grid, floors))


def test_explain_by_family_equals_the_sorted_family_search():
    rng = np.random.default_rng(3)
    freqs = np.fft.rfftfreq(12000, 1 / 12000)
    for t in range(400):
        amp = rng.exponential(size=freqs.size)
        lines = fault_lines(SKF_6205, float(rng.uniform(10, 50)))
        cfg = DetectorConfig(warn_db=float(rng.uniform(0, 12)))
        det = detect_mode(freqs, amp, lines[str(rng.choice(['outer', 'inner', 'cage']))], cfg)
        found = [p.peak_hz + rng.uniform(-3, 3) for p in det.peaks + det.sidebands
                 if math.isfinite(p.peak_hz)]
        family = np.array(found + list(rng.uniform(0, 6000, 50)))
        if t % 4 == 0:
            family = family[:0]
        assert repr(explain_by_family(det, family, 'x', 1.0, cfg)) == repr(reference_explain(
            det, family, 'x', 1.0, cfg))        # repr: NaN fields compare equal


def test_ball_band_floor_equals_cumsum_and_median():
    for rng, freqs, power in spectra(300, seed=4):
        for _ in range(5):
            lo = float(rng.uniform(0, freqs[-1]))
            hi = lo + float(rng.uniform(0, 30))
            halfwidth = float(rng.choice([15.0, 3.0, 1.0]))
            assert same(band_energy(freqs, power, lo, hi, halfwidth).floor,
                        reference_band_floor(freqs, power, lo, hi, halfwidth))


def test_explained_is_replace_of_explained_by():
    p = HarmonicPeak(2, 200.0, 201.5, 3.0, 1.5, 6.02)
    assert p.explained('inner') == replace(p, explained_by='inner')
    # explained() copies these fields by position: a new field must be added there too.
    assert [f.name for f in fields(HarmonicPeak)] == [
        'order', 'expected_hz', 'peak_hz', 'amplitude', 'floor', 'snr_db', 'explained_by']
