# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Line detection against a local floor, slip tolerance, explaining-away, alarm hysteresis."""

import numpy as np
import pytest

from bearing_sim_ros.dsp.detection import (
    ERROR,
    OK,
    WARN,
    AlarmStateMachine,
    DetectorConfig,
    detect_all,
    detect_mode,
)
from bearing_sim_ros.dsp.frequencies import fault_lines
from bearing_sim_ros.model.geometry import SKF_6205

SHAFT = 29.95


def spectrum_with_lines(lines_db, n=6001, df=1.0, seed=0):
    """Rayleigh noise floor (median 1) plus lines {freq_hz: snr_db} on a 1 Hz grid."""
    rng = np.random.default_rng(seed)
    freqs = np.arange(n) * df
    noise = np.abs(rng.normal(size=n) + 1j * rng.normal(size=n))
    amp = noise / np.median(noise)
    for f, db in lines_db.items():
        amp += 10 ** (db / 20) * np.exp(-0.5 * ((freqs - f) / 0.6) ** 2)
    amp[0] = 0.0
    return freqs, amp


def test_fundamental_and_harmonics_give_error_and_snr():
    lines = fault_lines(SKF_6205, SHAFT)
    f0 = lines['outer'].fundamental_hz
    freqs, amp = spectrum_with_lines({f0: 26.0, 2 * f0: 20.0, 3 * f0: 14.0})
    d = detect_mode(freqs, amp, lines['outer'], DetectorConfig())
    assert d.level == ERROR
    assert d.detected_harmonics == 3
    assert d.peak_hz == pytest.approx(f0, abs=0.3)
    assert d.snr_db == pytest.approx(26.0, abs=2.5)
    assert [p.order for p in d.peaks] == [1, 2, 3]


def test_warn_between_thresholds_and_ok_without_fundamental():
    line = fault_lines(SKF_6205, SHAFT)['outer']
    f0 = line.fundamental_hz
    freqs, amp = spectrum_with_lines({f0: 16.0, 2 * f0: 15.0})
    assert detect_mode(freqs, amp, line).level == WARN
    freqs, amp = spectrum_with_lines({2 * f0: 25.0, 3 * f0: 25.0})
    d = detect_mode(freqs, amp, line)
    assert d.level == OK and d.detected_harmonics == 2


def inner_lines(line, db, orders=(1,), sideband_db=14.0):
    """Inner-race lines: harmonics at ``db`` with their shaft-rate sidebands."""
    out = {}
    for k in orders:
        out[k * line.fundamental_hz] = db
        out[k * line.fundamental_hz - line.sideband_hz] = sideband_db
        out[k * line.fundamental_hz + line.sideband_hz] = sideband_db
    return out


def test_single_line_is_not_enough_with_min_harmonics_2():
    line = fault_lines(SKF_6205, SHAFT)['inner']
    freqs, amp = spectrum_with_lines(inner_lines(line, 30.0))
    assert detect_mode(freqs, amp, line, DetectorConfig(min_harmonics=2)).level == OK
    assert detect_mode(freqs, amp, line, DetectorConfig(min_harmonics=1)).level == ERROR


def test_slip_within_tolerance_is_found_beyond_it_is_not():
    line = fault_lines(SKF_6205, SHAFT)['outer']
    f_slip = line.fundamental_hz * (1 - 0.015)  # 1.5 % slip
    freqs, amp = spectrum_with_lines({k * f_slip: 24.0 for k in (1, 2, 3)})
    found = detect_mode(freqs, amp, line, DetectorConfig(tolerance=0.02))
    assert found.level == ERROR
    assert found.peak_hz == pytest.approx(f_slip, abs=0.3)
    assert found.peaks[2].peak_hz == pytest.approx(3 * f_slip, abs=0.5)
    # 4 % slip (4.3 Hz) is outside +-2 % (2.1 Hz) plus the +-1 bin resolution.
    f_far = line.fundamental_hz * (1 - 0.04)
    freqs, amp = spectrum_with_lines({k * f_far: 24.0 for k in (1, 2, 3)})
    assert detect_mode(freqs, amp, line, DetectorConfig(tolerance=0.02)).level == OK
    assert detect_mode(freqs, amp, line, DetectorConfig(tolerance=0.05)).level == ERROR


def test_inner_race_comb_does_not_raise_ball_or_outer():
    """Lines k BPFI +- j fs +- i (fs - fc) sit near 2xBSF harmonics; they are explained away."""
    lines = fault_lines(SKF_6205, SHAFT)
    inner = lines['inner']
    comb = {}
    for k in (1, 2, 3):
        c = k * inner.fundamental_hz
        comb[c] = 30.0
        for s in inner.modulations_hz:
            for j in (1, 2):
                comb[c - j * s] = 18.0
                comb[c + j * s] = 18.0
    comb[SHAFT] = 20.0
    comb[2 * SHAFT] = 20.0
    freqs, amp = spectrum_with_lines(comb)
    ball_alone = detect_mode(freqs, amp, lines['ball'])
    dets = detect_all(freqs, amp, lines)
    assert dets['inner'].level == ERROR
    assert {m: d.level for m, d in dets.items() if m != 'inner'} == {
        'outer': OK, 'ball': OK, 'cage': OK}
    # Without explaining-away this comb does look like a ball fault: the test is meaningful.
    assert ball_alone.level > OK
    assert any(p.explained_by == 'inner' for p in dets['ball'].peaks)


def test_two_unrelated_faults_are_both_reported():
    lines = fault_lines(SKF_6205, SHAFT)
    spec = {k * lines['outer'].fundamental_hz: 25.0 for k in (1, 2, 3)}
    spec.update(inner_lines(lines['inner'], 25.0, orders=(1, 2, 3)))
    freqs, amp = spectrum_with_lines(spec)
    dets = detect_all(freqs, amp, lines)
    assert dets['outer'].level == ERROR and dets['inner'].level == ERROR


def test_noise_only_spectrum_raises_nothing():
    lines = fault_lines(SKF_6205, SHAFT)
    raised = 0
    for seed in range(50):
        freqs, amp = spectrum_with_lines({}, seed=seed)
        raised += sum(d.level > OK for d in detect_all(freqs, amp, lines).values())
    assert raised <= 1  # 200 mode-windows of pure noise


def test_harmonics_above_the_spectrum_are_not_examined():
    line = fault_lines(SKF_6205, SHAFT)['inner']
    freqs, amp = spectrum_with_lines(inner_lines(line, 25.0), n=200)
    d = detect_mode(freqs, amp, line, DetectorConfig(harmonics=3, min_harmonics=1))
    assert np.isnan(d.peaks[1].snr_db) and np.isnan(d.peaks[2].snr_db)
    assert d.level == ERROR


def test_state_machine_raises_after_k_and_clears_after_m():
    sm = AlarmStateMachine(raise_after=3, clear_after=2)
    assert [sm.update(WARN) for _ in range(3)] == [False, False, True]
    assert sm.level == WARN
    # An interruption restarts the count.
    assert [sm.update(c) for c in (ERROR, ERROR, WARN, ERROR, ERROR)] == [False] * 5
    assert sm.update(ERROR) and sm.level == ERROR
    # Clearing to the highest level seen over the last M windows.
    assert not sm.update(OK)
    assert sm.update(WARN) and sm.level == WARN
    assert [sm.update(OK) for _ in range(2)] == [False, True] and sm.level == OK


def test_state_machine_raises_to_the_sustained_level():
    sm = AlarmStateMachine(raise_after=3, clear_after=3)
    for c in (ERROR, WARN, ERROR):
        sm.update(c)
    assert sm.level == WARN
    sm.reset()
    assert sm.level == OK


def test_state_machine_refuses_zero_counts():
    with pytest.raises(ValueError, match='raise_after'):
        AlarmStateMachine(0, 3)


def test_inner_race_needs_its_shaft_sidebands():
    """BPFI harmonics without any +-f_s sideband are not an inner-race signature."""
    line = fault_lines(SKF_6205, SHAFT)['inner']
    bare = {k * line.fundamental_hz: 25.0 for k in (1, 2, 3)}
    levels = []
    for seed in range(20):
        freqs, amp = spectrum_with_lines(bare, seed=seed)
        levels.append(detect_mode(freqs, amp, line).level)
        assert detect_mode(freqs, amp, line, DetectorConfig(inner_sidebands=0)).level == ERROR
    # A noise bin reaches 6 dB within +-1 bin of one of the two sideband positions with
    # probability ~1/3 (Rayleigh floor): a weak test against noise, a decisive one against a
    # comb of another mode that has no line at BPFI +- f_s.
    assert sum(lv > OK for lv in levels) <= 10
    freqs, amp = spectrum_with_lines(inner_lines(line, 25.0, orders=(1, 2, 3), sideband_db=9.0))
    d = detect_mode(freqs, amp, line)
    assert d.level == ERROR and d.detected_sidebands == 2


def test_error_from_the_harmonic_sum_when_no_line_reaches_error_db():
    """Three lines at 16 dB: none reaches 20 dB, their summed power (20.8 dB) does."""
    line = fault_lines(SKF_6205, SHAFT)['outer']
    f0 = line.fundamental_hz
    freqs, amp = spectrum_with_lines({k * f0: 16.0 for k in (1, 2, 3)})
    d = detect_mode(freqs, amp, line)
    assert max(p.snr_db for p in d.peaks) < 20.0
    assert d.sum_snr_db >= 20.0 and d.level == ERROR
    # Two lines at 13 dB are WARN only (sum 16 dB).
    freqs, amp = spectrum_with_lines({f0: 13.0, 2 * f0: 13.0})
    d = detect_mode(freqs, amp, line)
    assert d.level == WARN and d.sum_snr_db < 20.0


def test_cage_rate_sidebands_of_an_outer_race_fault_do_not_raise_ball_or_cage():
    """BPFO + 3 FTF lies within 2 % of 2 x BSF; cage-rate lines belong to the outer family."""
    lines = fault_lines(SKF_6205, SHAFT)
    outer, ftf = lines['outer'], lines['cage'].fundamental_hz
    comb = {}
    for k in (1, 2, 3, 4):
        comb[k * outer.fundamental_hz] = 30.0
        for j in (1, 2, 3):
            comb[k * outer.fundamental_hz - j * ftf] = 20.0
            comb[k * outer.fundamental_hz + j * ftf] = 20.0
    for j in (1, 2, 3):
        comb[j * ftf] = 20.0
    freqs, amp = spectrum_with_lines(comb)
    alone = {m: detect_mode(freqs, amp, lines[m]).level for m in ('ball', 'cage')}
    dets = detect_all(freqs, amp, lines)
    assert dets['outer'].level == ERROR
    assert {m: d.level for m, d in dets.items() if m != 'outer'} == {
        'inner': OK, 'ball': OK, 'cage': OK}
    assert alone['cage'] > OK  # the comb alone does look like a cage fault
