# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The bearing model tested against physics: balance, convergence, spectra, trends, API."""

import numpy as np
import pytest

from bearing_sim_ros.dsp.envelope import squared_envelope_spectrum
from bearing_sim_ros.model import BearingSimulator, ParameterError

FS = 12000
RESONANCE_BAND = (4250.0, 5750.0)      # around the default housing resonance (5 kHz)
PEAK_DB = 12.0                         # what counts as a peak above the local floor


def run(params, seconds=2.0, settle=0.5):
    sim = BearingSimulator(params)
    sim.step(int(settle * FS))
    return sim, sim.step_detailed(int(seconds * FS))


def envelope(x):
    return squared_envelope_spectrum(x, FS, band=RESONANCE_BAND)


def line(freqs, amp, target, tol=0.01):
    """Peak frequency and its height in dB over the median of +-20 % around ``target``."""
    near = (freqs > target * (1 - tol)) & (freqs < target * (1 + tol))
    i = np.argmax(np.where(near, amp, -np.inf))
    floor = np.median(amp[(freqs > 0.8 * target) & (freqs < 1.2 * target)])
    return freqs[i], 10 * np.log10(amp[i] / floor)


# -- API ---------------------------------------------------------------------------------------

def test_step_shape_units_and_defaults():
    sim = BearingSimulator()
    out = sim.step(1200)
    assert out.shape == (1200, 2) and out.dtype == np.float64
    assert sim.sample_rate == 12000
    assert sim.params['bearing.ball_count'] == 9
    assert np.all(np.isfinite(out))


def test_batches_are_bit_identical_to_one_long_call():
    params = {'defect.location': 'inner', 'seed': 7}
    whole = BearingSimulator(params).step(6 * 700)
    sim = BearingSimulator(params)
    parts = np.concatenate([sim.step(k) for k in (700, 1, 1699, 1200, 0, 600)])
    assert np.array_equal(whole, parts)


def test_same_seed_same_output_other_seed_other_noise():
    a = BearingSimulator({'seed': 1}).step(2000)
    b = BearingSimulator({'seed': 1}).step(2000)
    c = BearingSimulator({'seed': 2}).step(2000)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize('params, name, fragment', [
    ({'radial_load': -5.0}, 'radial_load', '[10, 4000] N'),
    ({'shaft_speed_rpm': 50000}, 'shaft_speed_rpm', '12000'),
    ({'defect.location': 'cage'}, 'defect.location', "'outer'"),
    ({'defect.width': 9e-3}, 'defect.width', 'ball'),
    ({'radial_load': 'heavy'}, 'radial_load', 'number'),
    ({'bearing.ball_count': 9.5}, 'bearing.ball_count', 'integer'),
    ({'no_such_param': 1}, 'no_such_param', 'unknown'),
    ({'sensor.resonance_hz': 7000.0}, 'sensor.resonance_hz', 'Nyquist'),
])
def test_bad_parameters_name_themselves_and_their_range(params, name, fragment):
    with pytest.raises(ParameterError) as err:
        BearingSimulator(params)
    assert err.value.name == name
    assert fragment in str(err.value)


def test_update_refuses_bad_and_fixed_values_and_changes_nothing():
    sim = BearingSimulator({'defect.location': 'outer'})
    ref = BearingSimulator({'defect.location': 'outer'})
    sim.step(500)
    ref.step(500)
    for bad in ({'radial_load': -1.0}, {'bearing.ball_count': 10}, {'sample_rate': 48000},
                {'defect.width': 8e-3}):
        with pytest.raises(ParameterError):
            sim.update(bad)
    assert np.array_equal(sim.step(1000), ref.step(1000))


def test_update_is_phase_continuous():
    sim = BearingSimulator({'defect.location': 'outer', 'noise.accel_std': 0.0})
    before = sim.step_detailed(6000)
    cage_before = sim.cage_speed
    sim.update({'shaft_speed_rpm': 1797.0, 'radial_load': 500.0})
    after = sim.step_detailed(6000)
    assert after.first_sample == before.first_sample + 6000
    # The cage neither jumps in speed nor in angle: its speed changes smoothly.
    assert after.cage_speed[0] == pytest.approx(cage_before, rel=1e-9)
    jumps = np.abs(np.diff(np.concatenate([before.model_accel, after.model_accel]), axis=0))
    assert jumps[5999].max() < 5 * np.percentile(jumps, 99.9)


# -- physics -----------------------------------------------------------------------------------

@pytest.mark.parametrize('params', [
    {}, {'radial_load': 800.0}, {'defect.location': 'outer'},
    {'defect.location': 'inner', 'shaft_speed_rpm': 1797.0, 'radial_load': 2000.0},
])
def test_static_balance_mean_contact_force_equals_load(params):
    sim, r = run(params, seconds=2.0)
    mean = r.contact_force.mean(axis=0)
    load = sim.params['radial_load']
    assert mean[1] == pytest.approx(-load, rel=0.01)
    assert abs(mean[0]) < 0.01 * load


def test_halving_the_step_changes_rms_below_1_percent_and_peak_not_at_all():
    params = {'defect.location': 'outer', 'noise.accel_std': 0.0}
    _, ref = run({**params, 'solver.substeps': 9}, seconds=2.0)
    _, fine = run({**params, 'solver.substeps': 18}, seconds=2.0)
    rms_ref = np.sqrt(np.mean(ref.accel ** 2))
    rms_fine = np.sqrt(np.mean(fine.accel ** 2))
    assert abs(rms_fine / rms_ref - 1) < 0.01
    f1, a1 = envelope(ref.accel[:, 1])
    f2, a2 = envelope(fine.accel[:, 1])
    target = 104.4
    assert line(f1, a1, target)[0] == line(f2, a2, target)[0]


def test_outer_race_defect_gives_bpfo_line():
    sim, r = run({'defect.location': 'outer'})
    f, a = envelope(r.accel[:, 1])
    bpfo = sim.frequencies().bpfo
    assert bpfo == pytest.approx(104.4, abs=0.1)          # paper's simulated BPFO
    peak, db = line(f, a, bpfo)
    assert peak == pytest.approx(bpfo, rel=0.01)
    assert db > PEAK_DB
    assert line(f, a, 2 * bpfo)[1] > PEAK_DB                # and its harmonic
    assert line(f, a, sim.frequencies().bpfi)[1] < PEAK_DB


def test_inner_race_defect_gives_bpfi_line_with_shaft_sidebands():
    sim, r = run({'defect.location': 'inner'})
    f, a = envelope(r.accel[:, 1])
    fr = sim.frequencies()
    assert fr.bpfi == pytest.approx(158.1, abs=0.1)         # paper's simulated BPFI
    peak, db = line(f, a, fr.bpfi)
    assert peak == pytest.approx(fr.bpfi, rel=0.01)
    assert db > PEAK_DB
    for side in (fr.bpfi - fr.shaft, fr.bpfi + fr.shaft):   # load-zone modulation
        assert line(f, a, side)[1] > PEAK_DB
    assert line(f, a, fr.shaft)[1] > PEAK_DB


@pytest.mark.parametrize('rpm, load', [(1750, 450), (1797, 800), (1200, 450)])
def test_healthy_bearing_has_no_defect_line(rpm, load):
    sim, r = run({'shaft_speed_rpm': rpm, 'radial_load': load})
    f, a = envelope(r.accel[:, 1])
    fr = sim.frequencies()
    for target in (fr.bpfo, fr.bpfi, fr.ball_defect):
        assert line(f, a, target)[1] < PEAK_DB


def test_ball_defect_gives_twice_bsf():
    sim, r = run({'defect.location': 'ball'}, seconds=4.0)
    f, a = envelope(r.accel[:, 1])
    fr = sim.frequencies()
    peak, db = line(f, a, fr.ball_defect)
    assert peak == pytest.approx(fr.ball_defect, rel=0.01)
    assert db > PEAK_DB


def test_cage_slip_trends_match_the_paper():
    def slip(rpm, load):
        sim = BearingSimulator({'shaft_speed_rpm': rpm, 'radial_load': load})
        sim.step(3000)
        return sim.cage_slip
    grid = {(rpm, load): slip(rpm, load) for rpm in (1000, 1750, 3600)
            for load in (100, 450, 2000)}
    assert all(s >= 0 for s in grid.values())
    for rpm in (1000, 1750, 3600):                            # falls as load rises
        assert grid[rpm, 100] > grid[rpm, 450] > grid[rpm, 2000]
    assert max(grid, key=grid.get) == (3600, 100)             # high speed, light load
    # High speed + heavy load skids less than high speed + light load (paper, conclusion 3).
    assert grid[3600, 2000] < grid[3600, 100]


def test_slip_is_an_outcome_of_drag_against_traction():
    thin = BearingSimulator({'lubricant.ball_drag_coefficient': 0.5})
    thick = BearingSimulator({'lubricant.ball_drag_coefficient': 8.0})
    thin.step(2000)
    thick.step(2000)
    assert 0 < thin.cage_slip < thick.cage_slip


def test_bpfo_amplitude_grows_with_defect_size():
    """Paper Figs. 14, 16, 17: the BPFO line grows with the defect (0.1778/0.3556/0.5334 mm).

    Checked in the spectrum, as the paper plots it, and in the full-band envelope spectrum.
    """
    raw, env = [], []
    for width in (0.1778e-3, 0.3556e-3, 0.5334e-3):
        sim, r = run({'defect.location': 'outer', 'defect.width': width,
                      'defect.depth': width})
        x = r.accel[:, 1]
        bpfo = sim.frequencies().bpfo
        window = np.hanning(x.size)
        freqs = np.fft.rfftfreq(x.size, 1 / FS)
        spectrum = np.abs(np.fft.rfft(x * window)) * 2 / window.sum()
        near = (freqs > bpfo * 0.99) & (freqs < bpfo * 1.01)
        raw.append(spectrum[near].max())
        f, a = squared_envelope_spectrum(x, FS)
        env.append(a[(f > bpfo * 0.99) & (f < bpfo * 1.01)].max())
    assert raw[0] < raw[1] < raw[2]
    assert env[0] < env[1] < env[2]


def test_ground_truth_impacts_come_at_bpfo():
    sim, r = run({'defect.location': 'outer'}, seconds=2.0)
    gaps = np.diff(r.impacts) / FS
    assert gaps.mean() == pytest.approx(1 / sim.frequencies().bpfo, rel=1e-3)
    assert r.impacts[0] >= r.first_sample


def test_impacts_on_batch_boundaries_are_counted_once():
    params = {'defect.location': 'inner'}
    whole = BearingSimulator(params).step_detailed(24000).impacts
    sim = BearingSimulator(params)
    parts = np.concatenate([sim.step_detailed(1200).impacts for _ in range(20)])
    np.testing.assert_allclose(parts, whole, rtol=0, atol=1e-6)
