# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Envelope analysis of bearing vibration: fault frequencies, band selection, detection.

NumPy/SciPy only; no rclpy. Modules:

- :mod:`.frequencies` fault lines per mode (BPFO, BPFI, 2 x BSF, FTF, harmonics, sidebands)
- :mod:`.kurtogram` spectral-kurtosis band selection (1/3-binary kurtogram)
- :mod:`.envelope` squared envelope spectrum, cepstrum pre-whitening
- :mod:`.detection` line detection against a local floor, explaining-away, alarm hysteresis
- :mod:`.config` parameter schema of the analyzer (shared with the ROS node)
- :mod:`.streaming` sliding-window analyzer over stamped batches
- :mod:`.synthetic` phenomenological fault signals for tests and benchmarks
"""

from .config import AnalyzerConfig
from .detection import ERROR, OK, WARN, AlarmStateMachine, DetectorConfig
from .envelope import cepstrum_prewhiten, squared_envelope_spectrum
from .frequencies import MODE_LABELS, MODES, FaultLine, fault_lines
from .kurtogram import BandChoice, kurtogram
from .streaming import (
    PushResult,
    StreamEvent,
    StreamingAnalyzer,
    WindowResult,
    analyse_block,
    analyse_record,
)

__all__ = [
    'ERROR', 'MODES', 'MODE_LABELS', 'OK', 'WARN', 'AlarmStateMachine', 'AnalyzerConfig',
    'BandChoice', 'DetectorConfig', 'FaultLine', 'PushResult', 'StreamEvent',
    'StreamingAnalyzer', 'WindowResult', 'analyse_block', 'analyse_record', 'cepstrum_prewhiten',
    'fault_lines', 'kurtogram', 'squared_envelope_spectrum',
]
