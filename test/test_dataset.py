# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``bearing-sim dataset``: a grid of scenarios into bags and a manifest, on any workers.

A small grid (2 speeds x healthy/outer race x 1 seed, 0.5 s each) is made once in this
process (workers=1); the same grid on 2 local worker processes and on a Dask LocalCluster
must give the same bytes, file for file. The manifest's fault frequencies are checked
against the bag's own envelope spectrum (physics, not the code's formula); resume skips
verified scenarios and redoes damaged or half-written ones; bad grids are one line.
"""

from __future__ import annotations

import csv
import filecmp
import json
import os
from pathlib import Path
import shutil

import numpy as np
import pytest

from bearing_sim_ros.cli import main
from bearing_sim_ros.datasets.generate import generate
from bearing_sim_ros.datasets.grid import GridError, load_grid, parse_grid

GRID_TEXT = """\
base:
  radial_load: 450.0
grid:
  shaft_speed_rpm: [1750, 1797]
  defect.location: [none, outer]
duration: 0.5
seeds: [3]
"""

slow = pytest.mark.slow     # worker processes and a Dask cluster: seconds, not milliseconds


def tree(root: Path) -> dict[str, bytes]:
    """Relative path -> bytes of every file under root."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob('*'))
            if p.is_file()}


@pytest.fixture(scope='module')
def grid_file(tmp_path_factory):
    path = tmp_path_factory.mktemp('grid') / 'grid.yaml'
    path.write_text(GRID_TEXT)
    return path


@pytest.fixture(scope='module')
def reference(grid_file, tmp_path_factory):
    """Make the grid in this process (workers=1): the reference dataset."""
    out = tmp_path_factory.mktemp('ref') / 'dataset'
    summary = generate(load_grid(grid_file), out, workers=1, progress=False)
    assert (summary.made, summary.skipped, summary.failed) == (4, 0, [])
    return out


def manifest(out: Path) -> list[dict[str, str]]:
    with open(out / 'manifest.csv', newline='') as fh:
        return list(csv.DictReader(fh))


def test_a_dataset_has_a_bag_per_scenario_and_a_manifest_of_them(reference):
    rows = manifest(reference)
    assert [(float(r['shaft_speed_rpm']), r['defect.location']) for r in rows] == [
        (1750.0, 'none'), (1750.0, 'outer'), (1797.0, 'none'), (1797.0, 'outer')]
    for row in rows:
        mcap = reference / row['file']
        assert mcap.is_file() and mcap.stat().st_size == int(row['bytes'])
        assert row['healthy'] == ('true' if row['defect.location'] == 'none' else 'false')
        assert row['seed'] == '3' and float(row['duration_s']) == 0.5
        assert int(row['samples']) == 6000 and int(row['sample_rate']) == 12000
    import pyarrow.parquet as pq

    table = pq.read_table(reference / 'manifest.parquet').to_pylist()
    assert [r['scenario_id'] for r in table] == [r['scenario_id'] for r in rows]
    # The same values in both files (CSV numbers are round-trip text).
    for parquet_row, csv_row in zip(table, rows, strict=True):
        for key, value in parquet_row.items():
            text = ('true' if value else 'false') if isinstance(value, bool) else str(value)
            assert text == csv_row[key] or float(csv_row[key]) == value, key
    assert not (reference / '.partial').exists()


def test_a_bag_is_the_one_simulate_writes_with_no_wall_clock_in_it(reference):
    from bearing_sim_ros import runinfo
    from bearing_sim_ros.bag.reader import BagReader
    from bearing_sim_ros.datasets.scenario import DATASET_START_NS

    row = manifest(reference)[1]
    bag = BagReader(reference / row['bag'])
    assert {'/vibration/accel', '/vibration/shaft_speed', '/vibration/cage_slip',
            '/vibration/ground_truth'} <= set(bag.topics)
    run = bag.metadata_record(runinfo.RUN)
    assert run['source'] == 'simulate' and run['recorder'] == 'bearing-sim dataset'
    assert run['dataset_scenario'] == row['scenario_id']
    assert run['created_at_ns'] == str(DATASET_START_NS)
    assert bag.metadata_record(runinfo.SOURCE)['time_ns'] == str(DATASET_START_NS)
    assert bag.start_time == DATASET_START_NS
    params = runinfo.decoded(bag.metadata_record(runinfo.PARAMETERS))
    assert params['defect.location'] == 'outer' and params['seed'] == 3


def envelope_peak(bag_dir: Path, low_hz: float, high_hz: float) -> tuple[float, float, float]:
    """Largest squared-envelope line of the bag's accel_y in (low, high): Hz, bin, prominence."""
    from rosbags.typesys import Stores, get_typestore

    from bearing_sim_ros.bag.layout import decode_points
    from bearing_sim_ros.bag.reader import BagReader
    from bearing_sim_ros.dsp.envelope import squared_envelope_spectrum

    store = get_typestore(Stores.ROS2_JAZZY)
    y = np.concatenate([decode_points(store.deserialize_cdr(m.data, m.type))[:, 1]
                        for m in BagReader(bag_dir).messages(['/vibration/accel'])])
    freqs, amp = squared_envelope_spectrum(y, 12000.0)
    inside = (freqs > low_hz) & (freqs < high_hz)
    k = np.argmax(amp[inside])
    return (float(freqs[inside][k]), float(freqs[1] - freqs[0]),
            float(amp[inside][k] / np.median(amp[inside])))


def test_the_manifest_bpfo_is_where_the_outer_race_bag_rings(reference):
    for row in manifest(reference):
        bpfo = float(row['bpfo_hz'])
        assert float(row['shaft_hz']) == pytest.approx(float(row['shaft_speed_rpm']) / 60)
        assert 0 < float(row['cage_slip']) < 0.05
        peak, resolution, prominence = envelope_peak(reference / row['bag'], 0.5 * bpfo,
                                                     1.5 * bpfo)
        if row['defect.location'] == 'outer':
            # The defect's impacts: the strongest envelope line is the manifest's BPFO.
            assert abs(peak - bpfo) <= resolution, (row['scenario_id'], peak, bpfo)
            assert prominence > 20
        else:
            assert prominence < 10        # healthy: no line stands out there


@slow
def test_two_local_workers_write_the_same_bytes(grid_file, reference, tmp_path):
    out = tmp_path / 'dataset'
    summary = generate(load_grid(grid_file), out, workers=2, progress=False)
    assert (summary.made, summary.failed) == (4, [])
    assert tree(out) == tree(reference)


@slow
def test_a_dask_cluster_writes_the_same_bytes(grid_file, reference, tmp_path):
    from dask.distributed import LocalCluster

    out = tmp_path / 'dataset'
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                      dashboard_address=None) as cluster:
        summary = generate(load_grid(grid_file), out, scheduler=cluster.scheduler_address,
                           progress=False)
    assert (summary.made, summary.failed) == (4, [])
    assert tree(out) == tree(reference)


def test_resume_skips_verified_scenarios_and_redoes_damaged_ones(grid_file, reference,
                                                                  tmp_path):
    out = tmp_path / 'dataset'
    shutil.copytree(reference, out)
    rows = manifest(out)
    (out / 'manifest.csv').unlink()
    damaged = out / rows[0]['file']                     # a flipped byte in the middle
    data = bytearray(damaged.read_bytes())
    data[len(data) // 2] ^= 0xFF
    damaged.write_bytes(bytes(data))
    # An interrupted run: the bag half-written in .partial, no sidecar, nothing in bags/.
    half = rows[2]['scenario_id']
    shutil.rmtree(out / 'bags' / half)
    (out / 'bags' / f'{half}.json').unlink()
    (out / '.partial' / half).mkdir(parents=True)
    (out / '.partial' / half / f'{half}_0.mcap').write_bytes(b'\x89MCAP0\r\n' + bytes(100))
    kept = {r['scenario_id']: os.stat(out / r['file']).st_ino for r in (rows[1], rows[3])}

    summary = generate(load_grid(grid_file), out, workers=1, progress=False)
    assert (summary.skipped, summary.made, summary.failed) == (2, 2, [])
    # Verified bags were left alone (same inode), the others rewritten; all as in one go.
    assert {i: os.stat(out / r['file']).st_ino for r in rows
            if (i := r['scenario_id']) in kept} == kept
    assert tree(out) == tree(reference)


def test_an_interrupted_run_keeps_what_is_done_and_the_next_one_finishes(grid_file, reference,
                                                                         tmp_path):
    out = tmp_path / 'dataset'
    calls = []

    def stop_after_a_scenario_and_a_half():
        calls.append(1)
        return len(calls) > 7           # 5 batches per scenario: stops inside the second

    summary = generate(load_grid(grid_file), out, workers=1, progress=False,
                       should_stop=stop_after_a_scenario_and_a_half)
    assert summary.interrupted and summary.made == 1 and summary.manifest is None
    assert not (out / 'manifest.csv').exists()
    assert len(list((out / 'bags').glob('*.json'))) == 1
    summary = generate(load_grid(grid_file), out, workers=1, progress=False)
    assert (summary.skipped, summary.made, summary.interrupted) == (1, 3, False)
    assert tree(out) == tree(reference)


BAD_GRIDS = [
    ('grid:\n  shaft_speed_rpm: [1750, 13000]\nduration: 1\n',
     'grid.shaft_speed_rpm[1]: 13000.0 is out of range: float in [60, 12000] rpm'),
    ('grid: {}\nduration: 1\n', 'grid: empty'),
    ('duration: 1\n', 'grid: empty'),
    ('grid:\n  radial_load: [450]\n  radial_load: [800]\nduration: 1\n',
     "line 3: key 'radial_load' is given twice"),
    ('grid:\n  shaft_sped_rpm: [1750]\nduration: 1\n',
     'grid.shaft_sped_rpm: unknown parameter; did you mean shaft_speed_rpm?'),
    ('grid:\n  radial_load: 450\nduration: 1\n', 'grid.radial_load: 450 is not a list'),
    ('grid:\n  radial_load: []\nduration: 1\n', 'grid.radial_load: an empty list'),
    ('grid:\n  radial_load: [450, 450.0]\nduration: 1\n', 'grid.radial_load[1]: 450.0 is given '
     'twice'),
    ('base:\n  radial_load: 450\ngrid:\n  radial_load: [800]\nduration: 1\n',
     'grid.radial_load: also set in base'),
    ('base:\n  bearing.ball_count: 99\ngrid:\n  radial_load: [800]\nduration: 1\n',
     'base.bearing.ball_count: 99 is out of range: int in [3, 60]'),
    ('grid:\n  defect.location: [outer, cage]\nduration: 1\n',
     "grid.defect.location[1]: 'cage' is not one of 'none', 'outer', 'inner', 'ball'"),
    ('grid:\n  defect.width: [0.001, 0.009]\nduration: 1\n',
     'defect.width: 0.009 m is not narrower than the ball'),
    ('grid:\n  radial_load: [450]\nduration: 0\n',
     'duration: 0.0 is out of range: float in (0, 86400] s'),
    ('grid:\n  radial_load: [450]\n', 'duration: missing'),
    ('grid:\n  radial_load: [450]\nduration: 1\nseeds: [0, -1]\n',
     'seeds[1]: -1 is out of range: int in [0, 2147483647]'),
    ('grid:\n  radial_load: [450]\nduration: 1\nspeeds: [1]\n', "unknown key 'speeds'"),
    ('grid:\n  seed: [1, 2]\nduration: 1\n', 'grid.seed: give the seeds as seeds:'),
    ('- 1\n- 2\n', 'not a grid: expected a mapping'),
    ('grid: [\n', 'not valid YAML'),
]


@pytest.mark.parametrize('text, expected', BAD_GRIDS)
def test_a_bad_grid_is_refused_in_one_line_before_any_work(text, expected, tmp_path, capsys):
    grid = tmp_path / 'grid.yaml'
    grid.write_text(text)
    out = tmp_path / 'dataset'
    assert main(['dataset', str(grid), '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('bearing-sim: error: '), err
    assert expected in err
    assert not out.exists()


def test_an_output_directory_of_another_grid_is_refused_in_one_line(reference, tmp_path,
                                                                     capsys):
    grid = tmp_path / 'other.yaml'
    grid.write_text(GRID_TEXT.replace('[1750, 1797]', '[1750, 1772]'))
    before = tree(reference)
    assert main(['dataset', str(grid), '--out', str(reference)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'holds the dataset of a different grid' in err
    assert tree(reference) == before
    stray = tmp_path / 'stray'
    stray.mkdir()
    (stray / 'notes.txt').write_text('mine')
    assert main(['dataset', str(grid), '--out', str(stray)]) == 2
    assert 'holds other files but no dataset.json' in capsys.readouterr().err


def test_workers_and_scheduler_are_one_or_the_other(grid_file, tmp_path, capsys):
    assert main(['dataset', str(grid_file), '--out', str(tmp_path / 'd'), '--workers', '2',
                 '--scheduler', 'tcp://127.0.0.1:1']) == 2
    assert 'give one' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(['dataset', str(grid_file), '--out', str(tmp_path / 'd'), '--workers', '0'])


def test_scenarios_are_the_product_of_the_axes_in_file_order():
    grid = parse_grid({'base': {'defect': {'location': 'outer'}},
                       'grid': {'shaft_speed_rpm': [1750, 1797], 'radial_load': [450, 800]},
                       'duration': [1, 2], 'seeds': [0, 1]})
    assert len(grid.scenarios) == 16
    first, last = grid.scenarios[0], grid.scenarios[-1]
    assert first.values == {'defect.location': 'outer', 'shaft_speed_rpm': 1750.0,
                            'radial_load': 450.0, 'seed': 0}
    assert (first.duration, last.duration, last.seed) == (1.0, 2.0, 1)
    assert [s.index for s in grid.scenarios] == list(range(16))
    assert len({s.id for s in grid.scenarios}) == 16
    # The identity of a scenario is its parameters: the same grid, the same fingerprint.
    again = parse_grid(json.loads(json.dumps({
        'base': {'defect.location': 'outer'},
        'grid': {'shaft_speed_rpm': [1750.0, 1797.0], 'radial_load': [450, 800]},
        'duration': [1.0, 2.0], 'seeds': [0, 1]})))
    assert again.fingerprint == grid.fingerprint
    with pytest.raises(GridError, match='seeds: 3 is not a list'):
        parse_grid({'grid': {'radial_load': [450]}, 'duration': 1, 'seeds': 3})


def test_the_example_grid_of_the_package_is_valid():
    from bearing_sim_ros.cli import _resolve_config

    grid = load_grid(_resolve_config('dataset_example.yaml'))
    assert len(grid.scenarios) >= 8
    assert filecmp.cmp(_resolve_config('dataset_example.yaml'),
                       Path(__file__).resolve().parent.parent / 'config' /
                       'dataset_example.yaml', shallow=False)


@slow
def test_ctrl_c_of_the_command_keeps_a_consistent_dataset_that_the_next_run_finishes(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    grid = tmp_path / 'grid.yaml'
    grid.write_text('grid:\n  shaft_speed_rpm: [1750, 1772, 1797, 1760]\n'
                    '  defect.location: [none, outer]\nduration: 2.0\n')
    out = tmp_path / 'dataset'
    proc = subprocess.Popen([sys.executable, '-m', 'bearing_sim_ros.cli', 'dataset', str(grid),
                             '--out', str(out), '--workers', '2'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not list((out / 'bags').glob('*.json')) and proc.poll() is None \
            and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 130:                       # stopped with scenarios left
        last = err.strip().splitlines()[-1]
        assert last.startswith('stopped by SIGINT: ') and 'the same command finishes' in last
        assert not (out / 'manifest.csv').exists()
        assert not any((out / '.partial').iterdir())  # half-written bags removed
    else:                                            # the machine finished first
        assert proc.returncode == 0, err
    summary = generate(load_grid(grid), out, workers=2, progress=False)
    assert summary.failed == [] and summary.made + summary.skipped == 8
    reference = tmp_path / 'reference'
    generate(load_grid(grid), reference, workers=1, progress=False)
    assert tree(out) == tree(reference)


@slow
def test_a_local_worker_dies_with_its_parent(tmp_path):
    """SIGKILL the process that started a worker: the worker ends too (it would run on)."""
    import signal
    import subprocess
    import sys
    import time

    import psutil

    parent = subprocess.Popen(
        [sys.executable, '-c',
         'import concurrent.futures as cf, multiprocessing, time\n'
         'from bearing_sim_ros.datasets.scenario import init_worker\n'
         'if __name__ == "__main__":\n'
         '    ctx = multiprocessing.get_context("spawn")\n'
         '    pool = cf.ProcessPoolExecutor(1, mp_context=ctx, initializer=init_worker,\n'
         '                                  initargs=(ctx.Event(),))\n'
         '    pool.submit(time.sleep, 120)\n'
         '    time.sleep(120)\n'],
        stdout=subprocess.PIPE, text=True)
    workers: list = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not workers:
            workers = [p for p in psutil.Process(parent.pid).children(recursive=True)
                       if 'spawn_main' in ' '.join(p.cmdline())
                       and 'resource_tracker' not in ' '.join(p.cmdline())]
            time.sleep(0.1)
        assert workers, 'no worker started'
        time.sleep(1.0)                  # the worker is in its task (time.sleep)
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        _, alive = psutil.wait_procs(workers, timeout=10)
        assert not alive, f'{len(alive)} worker(s) outlived their parent'
    finally:
        for proc in workers:
            try:
                proc.kill()
            except psutil.NoSuchProcess:
                pass
        if parent.poll() is None:
            parent.kill()
            parent.wait()
