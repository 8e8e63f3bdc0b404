# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Numbers as the text of ``/diagnostics`` values and log lines: never ``'nan'``.

A ``DiagnosticStatus`` value is a string; a monitor (rqt_robot_monitor, a dashboard parsing
``snr_db``) reads ``'nan'`` or ``'inf'`` as a number it cannot plot, or as text. A number that is
not known (a silent sensor, a window too short for a line, no shaft speed) is an **empty value**
(:func:`value_text`) and ``n/a`` in prose (:func:`prose_number`): "harmonic sum n/a", never
"harmonic sum nan dB".

No other module of the package is imported here.
"""

from __future__ import annotations

import math
import numbers


def value_text(value: float | int | str | None, fmt: str = '.3f') -> str:
    """Return ``value`` as a ``KeyValue.value``: ``fmt`` for a number, '' if it is not finite.

    Parameters
    ----------
    value : float, int, str or None
        A real number (NumPy's too) is formatted with ``fmt``; None, NaN and +-inf give ''; an
        integer, a bool or a string is written as is.
    fmt : str
        Format spec of a float, e.g. ``'.3f'``.

    >>> value_text(12.3456), value_text(float('nan')), value_text(None), value_text(3)
    ('12.346', '', '', '3')
    """
    if value is None:
        return ''
    if isinstance(value, numbers.Real) and not isinstance(value, numbers.Integral):
        return format(value, fmt) if math.isfinite(value) else ''
    return str(value)


def prose_number(value: float | None, fmt: str = '.1f', unit: str = '') -> str:
    """Return ``value`` with its unit for a sentence, or ``n/a`` if it is not finite.

    >>> prose_number(21.04, unit=' dB'), prose_number(float('nan'), unit=' dB')
    ('21.0 dB', 'n/a')
    """
    if value is None or not math.isfinite(value):
        return 'n/a'
    return f'{format(value, fmt)}{unit}'
