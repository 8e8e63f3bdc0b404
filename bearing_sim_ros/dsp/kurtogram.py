# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Spectral kurtosis band selection: a 1/3-binary kurtogram computed in the frequency domain.

The band tree is the one of Antoni's fast kurtogram: level ``k`` splits ``[0, sample_rate / 2]``
into ``2**k`` bands, and the intermediate level ``k + log2(3) - 1`` into ``3 * 2**(k-1)`` bands.
For each band the complex envelope is obtained directly from the FFT of the analyzed window (an
ideal band-pass with cosine-tapered edges, shifted to baseband and inverse-transformed with 2x
oversampling), and its spectral kurtosis is ``E|c|^4 / (E|c|^2)^2 - 2`` (0 for Gaussian noise,
large for repetitive impulses). Antoni's version obtains the same complex envelopes with a
quasi-analytic FIR filter bank and decimation; on a 1 s block the FFT route is simpler and just as
fast, and gives the same band ranking up to filter-shape differences.

References
----------
J. Antoni, "Fast computation of the kurtogram for the detection of transient faults",
Mechanical Systems and Signal Processing 21 (2007) 108-124.
J. Antoni, R. B. Randall, "The spectral kurtosis: application to the vibratory surveillance and
diagnostics of rotating machines", MSSP 20 (2006) 308-331.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np
from scipy import fft as sfft

from . import tables


@dataclass(frozen=True)
class BandChoice:
    """The band a kurtogram selected.

    Attributes
    ----------
    low_hz, high_hz : float
        Band edges, Hz.
    kurtosis : float
        Spectral kurtosis of the band's complex envelope (dimensionless, 0 for Gaussian noise).
    level : float
        Kurtogram level (``log2`` of the number of bands; 1/3 levels are fractional).
    """

    low_hz: float
    high_hz: float
    kurtosis: float
    level: float

    @property
    def centre_hz(self) -> float:
        """Band centre, Hz."""
        return 0.5 * (self.low_hz + self.high_hz)

    @property
    def bandwidth_hz(self) -> float:
        """Band width, Hz."""
        return self.high_hz - self.low_hz


def band_counts(max_level: int) -> list[int]:
    """Numbers of bands of the 1/3-binary tree up to ``max_level``: 1, 2, 3, 4, 6, 8, 12 ...

    Parameters
    ----------
    max_level : int
        Deepest binary level (``2**max_level`` bands), >= 0.
    """
    if max_level < 0:
        raise ValueError(f'max_level: must be >= 0, got {max_level}')
    counts = [1]
    for k in range(1, max_level + 1):
        if k >= 2:
            counts.append(3 * 2 ** (k - 2))
        counts.append(2 ** k)
    return sorted(set(counts))


EDGE_FRACTION = 0.1
"""Share of a band envelope (both ends together) left out of its kurtosis."""


def taper_weights(n: int, taper: int) -> np.ndarray:
    """Weights of ``n`` spectral bins with raised-cosine ramps of ``taper`` bins at each edge.

    Read-only and shared (:func:`.tables.taper`): multiply by it, do not write into it.
    """
    return tables.taper(n, taper)


def band_bins(n_samples: int, sample_rate: float, low_hz: float, high_hz: float
              ) -> tuple[int, int]:
    """Index range ``[i0, i1)`` of the rfft bins of an ``n_samples`` block inside a band."""
    df = sample_rate / n_samples
    n_bins = n_samples // 2 + 1
    i0 = max(1, int(math.ceil(low_hz / df - 1e-9)))
    i1 = min(n_bins, int(math.floor(high_hz / df + 1e-9)) + 1)
    return i0, max(i0, i1)


def _complex_envelope(spectrum: np.ndarray, i0: int, i1: int) -> np.ndarray:
    """Baseband complex envelope of the rfft bins ``[i0, i1)``, oversampled 2x."""
    seg = spectrum[i0:i1] * taper_weights(i1 - i0, max(1, (i1 - i0) // 20))
    n = sfft.next_fast_len(2 * len(seg))
    padded = np.zeros(n, dtype=complex)
    padded[:len(seg)] = seg
    return sfft.ifft(padded)


def spectral_kurtosis_of_band(spectrum: np.ndarray, i0: int, i1: int) -> float:
    """Spectral kurtosis ``E|c|^4 / (E|c|^2)^2 - 2`` of the complex envelope of bins [i0, i1)."""
    if i1 - i0 < 4:
        return float('nan')
    c = _complex_envelope(spectrum, i0, i1)
    # The FFT sees the block as periodic: where its last sample does not meet its first, the
    # jump is one big pulse at the ends of every band's envelope (after pre-whitening a sharp
    # 1/t pulse), which alone gives a low band a kurtosis in the hundreds. It is not in the
    # signal, so the ends are left out of the statistic.
    edge = int(len(c) * EDGE_FRACTION) // 2
    if edge:
        c = c[edge:len(c) - edge]
    p = np.abs(c) ** 2
    m2 = float(np.mean(p))
    if m2 <= 0.0:
        return float('nan')
    return float(np.mean(p * p) / (m2 * m2) - 2.0)


def kurtogram(x: np.ndarray, sample_rate: float, max_level: int = 5,
              min_bandwidth_hz: float = 0.0, max_hz: float | None = None
              ) -> tuple[list[tuple[float, float, float, float]], BandChoice]:
    """Compute the 1/3-binary kurtogram of a block and select the band of highest kurtosis.

    Parameters
    ----------
    x : array_like, shape (N,)
        Signal block (any unit; kurtosis is scale-free).
    sample_rate : float
        Sample rate, Hz.
    max_level : int
        Deepest binary level; the narrowest band is ``sample_rate / 2 / 2**max_level``.
    min_bandwidth_hz : float
        Bands narrower than this are not candidates (an envelope band must be wider than the
        highest fault line to be analyzed, or the lines fall outside the demodulated band).
    max_hz : float, optional
        Top of the band tree (default sample_rate / 2): the tree splits ``[0, max_hz]``.

    Returns
    -------
    table : list of (level, low_hz, high_hz, kurtosis)
        Every band evaluated.
    best : BandChoice
        The band with the highest kurtosis among the candidates (ties: the wider band).

    Raises
    ------
    ValueError
        If the block is too short or no band satisfies ``min_bandwidth_hz``.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 64:
        raise ValueError(f'x: need a 1-D block of >= 64 samples, got shape {x.shape}')
    return kurtogram_of_spectrum(sfft.rfft(x - x.mean()), x.size, sample_rate, max_level,
                                 min_bandwidth_hz, max_hz)


def kurtogram_of_spectrum(spectrum: np.ndarray, n_samples: int, sample_rate: float,
                          max_level: int = 5, min_bandwidth_hz: float = 0.0,
                          max_hz: float | None = None
                          ) -> tuple[list[tuple[float, float, float, float]], BandChoice]:
    """:func:`kurtogram` of the block whose rfft (mean removed) is ``spectrum``.

    The analyzer has that rfft already (pre-whitened or not); going back to the block and
    forward again would cost two FFTs for nothing. The bands of one level that have the same
    number of bins are demodulated together (one 2-D inverse FFT, row by row the same numbers
    as :func:`spectral_kurtosis_of_band` band by band).
    """
    nyq = 0.5 * sample_rate if max_hz is None else min(max_hz, 0.5 * sample_rate)
    table = []
    best = None
    for nb in band_counts(max_level):
        width = nyq / nb
        if width + 1e-9 < min_bandwidth_hz:
            continue
        level = math.log2(nb)
        edges = [(b * width, (b + 1) * width) for b in range(nb)]
        bins = [band_bins(n_samples, sample_rate, lo, hi) for lo, hi in edges]
        kurt = _level_kurtosis(spectrum, bins)
        for (lo, hi), k in zip(edges, kurt, strict=True):
            table.append((level, lo, hi, k))
            if math.isfinite(k) and (best is None or k > best.kurtosis):
                best = BandChoice(lo, hi, k, level)
    if best is None:
        raise ValueError(f'min_bandwidth_hz: {min_bandwidth_hz:g} Hz leaves no kurtogram band '
                         f'(allowed: at most {nyq:g} Hz, the top of the band tree)')
    return table, best


def _level_kurtosis(spectrum: np.ndarray, bins: list[tuple[int, int]]) -> list[float]:
    """Spectral kurtosis of every band ``[i0, i1)`` of one level, bands of equal size batched."""
    out = [float('nan')] * len(bins)
    groups: dict[int, list[int]] = {}
    for j, (i0, i1) in enumerate(bins):
        if i1 - i0 >= 4:
            groups.setdefault(i1 - i0, []).append(j)
    for width, members in groups.items():
        m = sfft.next_fast_len(2 * width)
        padded = np.zeros((len(members), m), dtype=complex)
        w = taper_weights(width, max(1, width // 20))
        for row, j in enumerate(members):
            i0 = bins[j][0]
            np.multiply(spectrum[i0:i0 + width], w, out=padded[row, :width])
        c = sfft.ifft(padded, axis=-1, overwrite_x=True)
        edge = int(m * EDGE_FRACTION) // 2      # block edges left out, as in the single band
        if edge:
            c = c[:, edge:m - edge]
        p = np.abs(c) ** 2
        m2 = np.mean(p, axis=1)
        m4 = np.mean(p * p, axis=1)
        for row, j in enumerate(members):
            out[j] = (float(m4[row] / (m2[row] * m2[row]) - 2.0) if m2[row] > 0.0
                      else float('nan'))
    return out
