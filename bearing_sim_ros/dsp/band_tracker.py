# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""When a stream's kurtogram band is selected again: hold it while the signal stays the same.

Selecting the demodulation band (:func:`.kurtogram.kurtogram_of_spectrum` over the band tree,
then the squared envelope spectra of the two candidates compared, :mod:`.streaming`) costs
more than the rest of a window's analysis. On a stationary signal it gives, window after
window, the same band or one of two near-equal neighbours; re-doing it every window buys
nothing. So a stream's :class:`BandTracker` keeps the band chosen and re-selects it only when
one of the following says that the signal, or what the band must show, may have changed:

1. **No band held**: the stream's first window, after any stream event (gap, overlap, rate
   change) or a new configuration, after a window without shaft speed.
2. **Speed**: the shaft speed moved by more than ``detect.tolerance`` (relative) from the
   speed at selection. The narrowest admissible bands and the envelope-spectrum range the two
   candidates are compared over scale with the fault lines, i.e. with the speed; within the
   detector's own speed tolerance the lines are "the same".
3. **Impulsiveness**: the spectral kurtosis of the held band, or that of the whole (whitened)
   band ``0 .. band.max_fraction x sample_rate`` (read from the ball mode's squared envelope,
   computed every window anyway, so free), differs from its value at selection by more than
   ``max(SK_CHANGE_SIGMAS x sigma, SK_CHANGE_FRACTION x |SK at selection|)``. ``sigma`` is the
   scatter of the kurtosis estimate of Gaussian noise, ``2 / sqrt(M)`` for ``M`` independent
   complex envelope samples (the band's bins, less the edges left out; delta method on
   ``E|c|^4 / (E|c|^2)^2`` for an exponential ``|c|^2``; measured 0.024 over 400 windows of
   noise at 12 kHz against 0.030 predicted): six sigma, so that noise alone practically never
   triggers. The relative part, because the estimate of an impulsive signal scatters in
   proportion to its value (CWRU 130: 1.4-2.8 window to window): a change by half is a new
   impulsive content (a fault appearing, growing, a load change), not scatter. A fault that
   appears in another band raises the whole band's kurtosis by about its own kurtosis times
   (its band's share of the whole band)^2.
4. **Age**: the window ends in a later period of :data:`BAND_MAX_AGE_S` of *stream time*
   (the window's end stamp, counted from the Unix epoch) than the window that selected the
   band. The band is thus never held longer than that (weak impulsiveness in another band, a
   fault too weak to move the whole band's kurtosis by six sigma, is still followed within
   that time: it bounds how much later than with a selection every window such a fault's race
   alarm can come). Why periods of the stamps rather than windows since selection: the schedule
   is then a property of the stream, not of when the analyzer started, so two analyzers of the
   same stream (live and replayed, or one restarted) select in the same windows, and give the
   same analysis, from the first period boundary they both see on. Without stamps (an offline
   call with no time axis) the age counts windows since selection.

The tracker holds per-stream state only (never share one between streams).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from .kurtogram import EDGE_FRACTION, BandChoice

BAND_MAX_AGE_S = 2.0
"""Longest a selected band is held, s of signal (4 windows at the default 0.5 s hop)."""
SK_CHANGE_SIGMAS = 6.0
"""A kurtosis change beyond this many noise standard deviations re-selects the band."""
SK_CHANGE_FRACTION = 0.5
"""A kurtosis change beyond this fraction of its value at selection re-selects the band."""


def kurtosis_noise_std(n_bins: int) -> float:
    """Return the scatter of the spectral kurtosis estimate of Gaussian noise, ``2 / sqrt(M)``.

    ``M = (1 - EDGE_FRACTION) x n_bins`` independent complex envelope samples (a band of
    ``n_bins`` rfft bins of a block has that many degrees of freedom; the kurtosis leaves the
    edges out, :data:`.kurtogram.EDGE_FRACTION`).
    """
    m = max(1.0, (1.0 - EDGE_FRACTION) * n_bins)
    return 2.0 / math.sqrt(m)


def kurtosis_changed(now: float, at_selection: float, n_bins: int) -> bool:
    """Whether a kurtosis moved from ``at_selection`` to ``now`` beyond scatter (rule 3)."""
    if not (math.isfinite(now) and math.isfinite(at_selection)):
        return math.isfinite(now) != math.isfinite(at_selection)
    limit = max(SK_CHANGE_SIGMAS * kurtosis_noise_std(n_bins),
                SK_CHANGE_FRACTION * abs(at_selection))
    return abs(now - at_selection) > limit


@dataclass(frozen=True)
class HeldBand:
    """A selected band and what it was selected on.

    Attributes
    ----------
    band : BandChoice
        The band (``kurtosis`` = its spectral kurtosis in the selecting window).
    bins : (int, int)
        Its rfft bins ``[i0, i1)``.
    shaft_hz : float
        Shaft speed at selection, Hz.
    full_kurtosis : float
        Spectral kurtosis of the whole whitened band at selection.
    full_bins : int
        Bins of the whole band.
    selected_at : int
        Window count of the tracker at selection.
    selected_end_ns : int or None
        End stamp of the selecting window, ns (None: no time axis).
    """

    band: BandChoice
    bins: tuple[int, int]
    shaft_hz: float
    full_kurtosis: float
    full_bins: int
    selected_at: int
    selected_end_ns: int | None = None


class BandTracker:
    """Holds one stream's kurtogram band and says when to select it again (module doc).

    Parameters
    ----------
    max_age_windows : int, optional
        Windows a band is held at most; default :data:`BAND_MAX_AGE_S` over the hop, set by
        the analyzer. 1 = select every window (the behaviour before the tracker; benches).

    Attributes
    ----------
    selections : int
        Windows in which the band was selected.
    windows : int
        Windows seen.
    reasons : dict
        Why the band was selected -> count (``'none held'``, ``'speed'``, ``'band kurtosis'``,
        ``'full-band kurtosis'``, ``'age'``).
    """

    def __init__(self, max_age_windows: int | None = None):
        self.max_age_windows = max_age_windows
        self.held: HeldBand | None = None
        self.selections = 0
        self.windows = 0
        self.reasons: dict[str, int] = {}

    def reset(self) -> None:
        """Forget the held band (stream event, new configuration)."""
        self.held = None

    def age_limit(self, hop_s: float) -> int:
        """Windows a band may be held at this hop (>= 1)."""
        if self.max_age_windows is not None:
            return max(1, int(self.max_age_windows))
        return max(1, int(math.floor(BAND_MAX_AGE_S / hop_s + 1e-9)))

    def age_period_ns(self, hop_s: float) -> int:
        """Length of the stream-time periods of rule 4 at this hop, ns."""
        return max(1, round(self.age_limit(hop_s) * hop_s * 1e9))

    def stale(self, shaft_hz: float, full_kurtosis: float, tolerance: float, hop_s: float,
              end_ns: int | None = None) -> str | None:
        """Say why the held band must be selected again before this window, or None to keep it.

        Rules 1, 2, 4 and the whole band's kurtosis of rule 3 (module doc). ``end_ns`` is the
        window's end stamp, ns (rule 4 in stream time); None counts windows instead.
        """
        self.windows += 1
        held = self.held
        if held is None:
            return 'none held'
        if self._aged(held, hop_s, end_ns):
            return 'age'
        if abs(shaft_hz - held.shaft_hz) > tolerance * held.shaft_hz:
            return 'speed'
        if kurtosis_changed(full_kurtosis, held.full_kurtosis, held.full_bins):
            return 'full-band kurtosis'
        return None

    def _aged(self, held: HeldBand, hop_s: float, end_ns: int | None) -> bool:
        limit = self.age_limit(hop_s)
        if limit == 1:
            return True
        if end_ns is None or held.selected_end_ns is None:
            return self.windows - held.selected_at >= limit
        period = self.age_period_ns(hop_s)
        return end_ns // period != held.selected_end_ns // period

    def band_stale(self, band_kurtosis: float) -> str | None:
        """Say why the held band must be selected again given its kurtosis now, or None.

        Rule 3 for the held band itself (module doc).
        """
        held = self.held
        assert held is not None
        if kurtosis_changed(band_kurtosis, held.band.kurtosis, held.bins[1] - held.bins[0]):
            return 'band kurtosis'
        return None

    def hold(self, band: BandChoice, bins: tuple[int, int], shaft_hz: float,
             full_kurtosis: float, full_bins: int, reason: str,
             end_ns: int | None = None) -> None:
        """Keep ``band``, selected in this window (ending at ``end_ns``, ns) for ``reason``."""
        self.held = HeldBand(band, bins, float(shaft_hz), full_kurtosis, full_bins,
                             self.windows, end_ns)
        self.selections += 1
        self.reasons[reason] = self.reasons.get(reason, 0) + 1
