# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Read-only tables shared by every analyzer of a process: windows, frequency axes, tapers.

One process may analyse tens of streams of the same layout (``sample_rate``, window length);
each of their windows needs the same Hann window, the same ``rfftfreq`` axis, the same band
tapers. They are computed once per shape and kept here, module-wide, so that 32 analyzers of
the same settings hold one copy, not 32, and no window recomputes them (``numpy.hanning`` of
12 000 samples costs more than the rfft it weights).

Thread safety: the caches are :func:`functools.lru_cache` (safe to call from several threads;
two threads missing the same entry at once both compute it, one result is kept, both are
equal) and every array they return is **read-only** (``flags.writeable = False``), so no
analyzer can change what another one reads. Per-stream state (the window buffer, the envelope
average, the alarm machines, the held band) is never kept here. The FFTs themselves go
through :mod:`scipy.fft`, whose pocketfft backend keeps its own per-thread plan cache, and
release the GIL, so analyzers of different streams may run their windows on a thread pool.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import fft as sfft


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@functools.lru_cache(maxsize=16)
def hann(n: int) -> np.ndarray:
    """Symmetric Hann window of ``n`` samples (``numpy.hanning(n)``), read-only."""
    return _read_only(np.hanning(n))


@functools.lru_cache(maxsize=16)
def hann_sum(n: int) -> float:
    """Sum of :func:`hann` ``(n)`` (the amplitude normalisation of a Hann spectrum)."""
    return float(hann(n).sum())


@functools.lru_cache(maxsize=16)
def rfft_freqs(n: int, sample_rate: float) -> np.ndarray:
    """``scipy.fft.rfftfreq(n, 1 / sample_rate)``, Hz, read-only."""
    return _read_only(sfft.rfftfreq(n, 1.0 / sample_rate))


@functools.lru_cache(maxsize=64)
def taper(n: int, ramp: int) -> np.ndarray:
    """Weights of ``n`` spectral bins with raised-cosine ramps of ``ramp`` bins at each edge.

    Read-only; :func:`.kurtogram.taper_weights` documents the shape. A stream needs a handful
    (the band tree's widths at one rate, its band, the whole band); 64 entries of at most a
    few 10 kB bound the memory whatever the speeds.
    """
    w = np.ones(n)
    t = min(ramp, n // 2)
    if t > 0:
        r = 0.5 - 0.5 * np.cos(np.pi * (np.arange(t) + 0.5) / t)
        w[:t] = r
        w[n - t:] = r[::-1]
    return _read_only(w)


def cache_info() -> dict[str, functools._CacheInfo]:
    """Hits, misses and sizes of the shared tables (for benches and tests)."""
    return {f.__name__: f.cache_info() for f in (hann, hann_sum, rfft_freqs, taper)}
