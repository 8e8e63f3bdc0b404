# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Fault lines of the envelope spectrum for each defect mode at a shaft speed.

The kinematic formulas live in :class:`bearing_sim_ros.model.geometry.BearingGeometry` (one
source of truth); this module only arranges them per fault mode with harmonics and the
modulation sidebands a detector looks at.

References
----------
R. B. Randall, J. Antoni, "Rolling element bearing diagnostics - A tutorial", Mechanical Systems
and Signal Processing 25 (2011) 485-520, sec. 2 (fault frequencies and their modulation).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
import functools
import math
from typing import Any

from bearing_sim_ros.model.geometry import BearingGeometry

MODES: tuple[str, ...] = ('outer', 'inner', 'ball', 'cage')
"""Fault modes in publishing order."""

MODE_LABELS: dict[str, str] = {
    'outer': 'outer race', 'inner': 'inner race', 'ball': 'ball', 'cage': 'cage',
}
"""Human-readable name of each mode (used in DiagnosticStatus names)."""


@dataclass(frozen=True)
class FaultLine:
    """The envelope-spectrum signature of one fault mode.

    Attributes
    ----------
    mode : str
        One of :data:`MODES`.
    fundamental_hz : float
        First line, Hz: BPFO (outer), BPFI (inner), 2 x BSF (ball, it strikes both races once
        per spin revolution) or FTF (cage).
    modulations_hz : tuple of float
        Spacings of the modulation sidebands around each harmonic, Hz, main one first: for an
        inner-race defect the shaft frequency (the defect turns through the load zone once per
        revolution) and shaft - cage (its passage relative to the ball set); for a ball defect
        the cage frequency; none for the outer race and the cage.
    shaft_hz : float
        Shaft frequency the lines were computed for, Hz.
    cage_hz : float
        Cage frequency (FTF), Hz, 0 if unknown. Besides the mode's own modulations, any
        race signature can carry cage-rate sidebands (non-uniform ball loading or spacing moves
        with the cage); they are used to explain lines away between modes, never as evidence.
    """

    mode: str
    fundamental_hz: float
    modulations_hz: tuple[float, ...]
    shaft_hz: float
    cage_hz: float = 0.0

    @property
    def sideband_hz(self) -> float:
        """Main sideband spacing, Hz (0 if the mode has none)."""
        return self.modulations_hz[0] if self.modulations_hz else 0.0

    def harmonic(self, order: int) -> float:
        """Frequency of harmonic ``order`` (1 = fundamental), Hz."""
        return order * self.fundamental_hz

    def harmonics(self, count: int) -> tuple[float, ...]:
        """Return the first ``count`` harmonics, Hz."""
        return tuple(self.harmonic(k) for k in range(1, count + 1))

    def sidebands(self, order: int = 1) -> tuple[float, float]:
        """Lower and upper modulation sideband of harmonic ``order``, Hz (equal if none)."""
        centre = self.harmonic(order)
        return centre - self.sideband_hz, centre + self.sideband_hz


def fault_lines(geometry: BearingGeometry, shaft_hz: float) -> dict[str, FaultLine]:
    """Fault lines of every mode at a shaft speed (no slip; slip is the detector's tolerance).

    Parameters
    ----------
    geometry : BearingGeometry
        The monitored bearing.
    shaft_hz : float
        Shaft rotation frequency, Hz (> 0).

    Returns
    -------
    dict
        Mode name -> :class:`FaultLine`, in the order of :data:`MODES`.

    Raises
    ------
    ValueError
        If ``shaft_hz`` is not a finite positive number.

    Examples
    --------
    >>> from bearing_sim_ros.model.geometry import SKF_6205
    >>> round(fault_lines(SKF_6205, 1750 / 60)['inner'].fundamental_hz, 2)
    157.94
    """
    if not (isinstance(shaft_hz, (int, float)) and math.isfinite(shaft_hz) and shaft_hz > 0):
        raise ValueError(f'shaft_hz: must be a finite number > 0 Hz, got {shaft_hz!r}')
    # A new dict each call (the caller may change it), of the shared frozen FaultLines.
    return dict(_fault_lines(geometry, float(shaft_hz)))


@functools.lru_cache(maxsize=256)
def _fault_lines(geometry: BearingGeometry, shaft_hz: float) -> dict[str, FaultLine]:
    """Compute :func:`fault_lines`, cached per (geometry, speed).

    A stream at constant speed asks for the same table twice a window (thread-safe; the
    FaultLines are frozen).
    """
    f = geometry.frequencies(shaft_hz)
    return {
        'outer': FaultLine('outer', f.bpfo, (), f.shaft, f.ftf),
        'inner': FaultLine('inner', f.bpfi, (f.shaft, f.shaft - f.ftf), f.shaft, f.ftf),
        'ball': FaultLine('ball', f.ball_defect, (f.ftf,), f.shaft, f.ftf),
        'cage': FaultLine('cage', f.ftf, (), f.shaft, f.ftf),
    }


BEARING_KEYS: tuple[str, ...] = ('bearing.ball_diameter', 'bearing.pitch_diameter',
                                 'bearing.ball_count', 'bearing.contact_angle_deg')
"""Parameter names (shared with :mod:`bearing_sim_ros.model.params`) that set the geometry."""


def geometry_from_params(params: Mapping[str, Any]) -> BearingGeometry:
    """Build the bearing geometry from ``bearing.*`` parameters (SI, angle in degrees).

    Missing keys keep the :class:`BearingGeometry` defaults (SKF 6205).
    """
    defaults = BearingGeometry()
    return BearingGeometry(
        ball_diameter=float(params.get('bearing.ball_diameter', defaults.ball_diameter)),
        pitch_diameter=float(params.get('bearing.pitch_diameter', defaults.pitch_diameter)),
        ball_count=int(params.get('bearing.ball_count', defaults.ball_count)),
        contact_angle=math.radians(float(params.get('bearing.contact_angle_deg',
                                                    math.degrees(defaults.contact_angle)))),
    )
