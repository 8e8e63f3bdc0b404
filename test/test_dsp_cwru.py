# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Real data: the CWRU excerpts of test/data (drive-end accelerometer, 0 hp)."""

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from bearing_sim_ros.dsp.config import AnalyzerConfig
from bearing_sim_ros.dsp.detection import OK
from bearing_sim_ros.dsp.streaming import analyse_record

DATA = Path(__file__).resolve().parent / 'data'
G = 9.80665


def load(name, record):
    m = scipy.io.loadmat(DATA / name)
    x = m[f'X{record}_DE_time'].ravel() * G
    rpm = float(m[f'X{record}RPM'].ravel()[0])
    return x, rpm


@pytest.mark.parametrize('prewhiten', [False, True])
@pytest.mark.parametrize('name, record, mode', [
    ('IR007_0_excerpt.mat', '105', 'inner'),
    ('OR007at6_0_excerpt.mat', '130', 'outer'),
])
def test_faulty_record_raises_its_mode_only(name, record, mode, prewhiten):
    x, rpm = load(name, record)
    cfg = AnalyzerConfig.from_params({'prewhiten': prewhiten})
    windows, analyzer = analyse_record(x, 12000, rpm / 60, config=cfg)
    assert len(windows) == 11
    raised = {m for m, lv in analyzer.levels.items() if lv > OK}
    assert raised == {mode}
    snr = np.median([w.detections[mode].snr_db for w in windows])
    assert snr > cfg.detector.warn_db
    peak = np.median([w.detections[mode].peak_hz for w in windows])
    assert peak == pytest.approx(windows[0].detections[mode].expected_hz, rel=0.01)


def test_normal_record_at_48khz_raises_nothing():
    x, rpm = load('Normal_0_excerpt.mat', '097')
    cfg = AnalyzerConfig.from_params({'sample_rate': 48000})
    windows, analyzer = analyse_record(x, 48000, rpm / 60, config=cfg)
    assert len(windows) == 9
    assert all(w.sample_rate == 48000 for w in windows)
    assert analyzer.levels == {'outer': OK, 'inner': OK, 'ball': OK, 'cage': OK}
    assert not any(w.changed for w in windows)
