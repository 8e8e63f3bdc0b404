# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Make a labelled dataset from a grid: one bag per scenario, a manifest, resumable.

:func:`generate` checks the output directory against the grid (``dataset.json``), skips
every scenario already done and verified (:func:`~.manifest.verified_sidecar`), runs the
others as one task each (:func:`~.scenario.run_scenario`) on

- the calling process (``workers=1``),
- local worker processes (``concurrent.futures.ProcessPoolExecutor``, ``spawn``), or
- an existing Dask cluster (``scheduler='tcp://host:8786'``, :mod:`dask.distributed`); its
  workers need ``bearing_sim_ros`` installed, not the output directory: the bag files come
  back with the result,

and writes the manifest once every scenario is done. A bag is written under ``.partial/``
and moved to ``bags/`` when complete; its sidecar comes last, so an interrupted run (Ctrl-C,
SIGTERM, a killed worker or client) leaves only whole, recorded bags and the next run redoes
the rest.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
import json
import os
from pathlib import Path
import shutil
import time
from typing import Any

from .grid import Grid, Scenario
from .manifest import (
    BAGS,
    DATASET_RECORD,
    MANIFEST_CSV,
    MANIFEST_PARQUET,
    PARTIAL,
    bag_dir,
    manifest_row,
    sidecar_path,
    verified_sidecar,
    write_atomic,
    write_manifest,
    write_sidecar,
)
from .scenario import (
    ScenarioTask,
    file_digest,
    init_worker,
    run_fields,
    run_scenario,
    set_stop,
)

POLL_S = 0.2
"""How often a waiting client looks at its stop request, s."""


class DatasetError(Exception):
    """A dataset that cannot be made as asked (one line for the user)."""


@dataclass
class DatasetSummary:
    """What :func:`generate` did.

    Attributes
    ----------
    scenarios : int
        Scenarios of the grid.
    skipped : int
        Done and verified before this run.
    made : int
        Made by this run.
    failed : list of (id, error)
    interrupted : bool
        Stopped by ``should_stop`` before every scenario was done (no manifest written).
    wall_s : float
        Seconds this run took.
    simulated_s : float
        Seconds of signal made by this run.
    manifest : tuple of Path, or None
        The CSV and Parquet manifests, when every scenario is done.
    """

    scenarios: int
    skipped: int = 0
    made: int = 0
    failed: list[tuple[str, str]] = field(default_factory=list)
    interrupted: bool = False
    wall_s: float = 0.0
    simulated_s: float = 0.0
    manifest: tuple[Path, Path] | None = None


def environment() -> dict[str, str]:
    """Return this process's ROS distro and domain, as ``bearing-sim simulate`` records them."""
    from bearing_sim_ros.bag.meta import ros_distro

    return {'ros_distro': ros_distro(), 'ros_domain_id': os.environ.get('ROS_DOMAIN_ID', '0')}


def prepare_output(out: Path, grid: Grid) -> dict[str, Any]:
    """Create ``out`` or check that it holds this grid's dataset; return its record.

    A new directory (or an empty one) gets ``dataset.json``: the resolved grid and the
    environment fields every bag records, kept for the runs that resume it, so a resumed
    dataset is the same bytes as one made in one go.

    Raises
    ------
    DatasetError
        ``out`` is a file, holds another grid's dataset, or holds other files.
    """
    from bearing_sim_ros import __version__

    if out.exists() and not out.is_dir():
        raise DatasetError(f'--out {out}: is a file, not a directory')
    record_path = out / DATASET_RECORD
    if record_path.exists():
        try:
            record = json.loads(record_path.read_text())
            fingerprint = record['fingerprint']
            record['environment']['ros_distro']
        except (OSError, ValueError, KeyError, TypeError):
            raise DatasetError(f'--out {out}: {DATASET_RECORD} is damaged; give a new '
                               'directory') from None
        if fingerprint != grid.fingerprint:
            raise DatasetError(
                f'--out {out}: holds the dataset of a different grid ({record.get("scenarios")}'
                f' scenarios, fingerprint {fingerprint[:12]}, this grid {grid.fingerprint[:12]});'
                ' give a new directory or the grid it was made from')
        return record
    if out.exists() and any(out.iterdir()):
        what = 'a manifest' if (out / MANIFEST_CSV).exists() else 'other files'
        raise DatasetError(f'--out {out}: holds {what} but no {DATASET_RECORD}; give a new '
                           'or an empty directory')
    try:
        (out / BAGS).mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise DatasetError(f'--out {out}: cannot create it: {err.strerror}') from None
    record = {**grid.record(), 'package_version': __version__, 'environment': environment()}
    write_atomic(record_path, json.dumps(record, indent=1, sort_keys=True).encode())
    return record


def _clear(out: Path, scenario_id: str) -> None:
    """Remove what an unverified scenario left (bag, sidecar, partial bag)."""
    sidecar_path(out, scenario_id).unlink(missing_ok=True)
    for path in (bag_dir(out, scenario_id), out / PARTIAL / scenario_id):
        if path.exists():
            shutil.rmtree(path)


def _store(out: Path, scenario: Scenario, result: Mapping[str, Any]) -> dict[str, Any]:
    """Put a finished scenario's bag in place and write its sidecar (the last step)."""
    partial = out / PARTIAL / scenario.id
    data = result.get('data')
    if data is not None:                 # a Dask worker sent the files back
        if partial.exists():
            shutil.rmtree(partial)
        partial.mkdir(parents=True)
        for name, content in data.items():
            write_atomic(partial / name, content)
    for name, (size, digest) in result['files'].items():
        if file_digest(partial / name) != (size, digest):
            raise DatasetError(f'scenario {scenario.id}: {name} changed between the worker '
                               'and the client (size or SHA-256 differ)')
    final = bag_dir(out, scenario.id)
    if final.exists():
        shutil.rmtree(final)
    os.replace(partial, final)
    return write_sidecar(out, scenario, result)


class _Runner:
    """Runs tasks and yields their results as they finish; ``stop()`` ends it early."""

    def results(self, tasks: list[ScenarioTask]) -> Iterator[dict[str, Any]]:
        raise NotImplementedError

    def stop(self) -> None:
        """Ask running tasks to stop and drop the queued ones."""

    def close(self) -> None:
        """Release workers."""


class _InProcess(_Runner):
    def __init__(self, should_stop: Callable[[], bool] | None):
        self._previous = set_stop(should_stop)
        self._stopped = False

    def results(self, tasks):
        for task in tasks:
            if self._stopped:
                return
            yield run_scenario(task)

    def stop(self):
        self._stopped = True

    def close(self):
        set_stop(self._previous)


class _LocalPool(_Runner):
    def __init__(self, workers: int, should_stop: Callable[[], bool] | None):
        import concurrent.futures as cf
        import multiprocessing

        context = multiprocessing.get_context('spawn')   # fresh interpreters, no forked threads
        self._event = context.Event()
        self._pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=context,
                                            initializer=init_worker, initargs=(self._event,))
        self._should_stop = should_stop

    def results(self, tasks):
        import concurrent.futures as cf

        pending = {self._pool.submit(run_scenario, task) for task in tasks}
        try:
            while pending:
                done, pending = cf.wait(pending, timeout=POLL_S,
                                        return_when=cf.FIRST_COMPLETED)
                for future in done:
                    if not future.cancelled():
                        yield future.result()
                if self._should_stop is not None and self._should_stop():
                    self.stop()
                if self._event.is_set():
                    # Queued scenarios never start; running ones stop after their batch.
                    pending = {f for f in pending if not f.cancel()}
        finally:
            for future in pending:
                future.cancel()

    def stop(self):
        self._event.set()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


class _Dask(_Runner):
    def __init__(self, scheduler: str, should_stop: Callable[[], bool] | None):
        from dask.distributed import Client

        try:
            self._client = Client(scheduler, timeout='10s')
        except (OSError, TimeoutError, ValueError) as err:
            raise DatasetError(f'--scheduler {scheduler}: cannot connect: '
                               f'{err or type(err).__name__}') from None
        self._should_stop = should_stop
        self._futures: list = []

    def results(self, tasks):
        # Each scenario is one task; pure=False: never served from a previous run's cache.
        self._futures = self._client.map(run_scenario, tasks, pure=False)
        ids = {future.key: task.id for future, task in zip(self._futures, tasks, strict=True)}
        pending = list(self._futures)
        while pending:
            done = [f for f in pending if f.done()]
            pending = [f for f in pending if not f.done()]
            for future in done:
                if future.status == 'cancelled':
                    continue
                try:
                    yield future.result()
                except Exception as err:  # noqa: BLE001 - a lost worker, a task that raised
                    yield {'id': ids[future.key], 'status': 'failed',
                           'error': f'the Dask task failed: {err or type(err).__name__}'}
            if self._should_stop is not None and self._should_stop():
                self.stop()
                return
            if pending and not done:
                time.sleep(POLL_S)

    def stop(self):
        self._client.cancel([f for f in self._futures if not f.done()])

    def close(self):
        self._client.close()


def generate(grid: Grid, out: str | os.PathLike, workers: int | None = None,
             scheduler: str | None = None, progress: bool = True,
             should_stop: Callable[[], bool] | None = None) -> DatasetSummary:
    """Make (or complete) the dataset of ``grid`` in ``out``.

    Parameters
    ----------
    grid : Grid
        From :func:`~.grid.load_grid`.
    out : path-like
        Dataset directory: new, empty, or made from the same grid (then resumed).
    workers : int, optional
        Local worker processes (default: the core count; 1 runs in this process). Ignored with
        ``scheduler``.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``): run the scenarios on its cluster.
    progress : bool
        Show a progress bar (tqdm) on stderr.
    should_stop : callable, optional
        Asked while waiting (a signal handler's flag): when it says yes, running scenarios stop
        after their current batch, nothing new starts, and the summary says ``interrupted``.

    Raises
    ------
    DatasetError
        The output directory holds another grid's dataset, or cannot be written.
    """
    from tqdm import tqdm  # type: ignore[import-untyped]

    out = Path(out)
    wall0 = time.perf_counter()
    dask = _Dask(scheduler, should_stop) if scheduler else None    # connect before any work
    try:
        record = prepare_output(out, grid)
    except DatasetError:
        if dask is not None:
            dask.close()
        raise
    env = record['environment']
    summary = DatasetSummary(scenarios=len(grid.scenarios))
    sidecars: dict[str, dict[str, Any]] = {}
    todo: list[Scenario] = []
    for scenario in grid.scenarios:
        checked = verified_sidecar(out, scenario)
        if checked is None:
            _clear(out, scenario.id)
            todo.append(scenario)
        else:
            sidecars[scenario.id] = checked
    summary.skipped = len(sidecars)
    by_id = {s.id: s for s in todo}
    local_dir = str(out / PARTIAL)
    runner: _Runner
    if dask is not None:
        runner, work_dir = dask, None
    elif (workers or os.cpu_count() or 1) <= 1 or len(todo) <= 1:
        runner, work_dir = _InProcess(should_stop), local_dir
    else:
        runner = _LocalPool(min(workers or os.cpu_count() or 1, len(todo)), should_stop)
        work_dir = local_dir
    tasks = [ScenarioTask(id=s.id, values=s.values, duration=s.duration,
                          run_fields=run_fields(s.id, env), work_dir=work_dir) for s in todo]
    bar = tqdm(total=len(grid.scenarios), initial=summary.skipped, unit='scenario',
               desc='dataset', disable=not progress, dynamic_ncols=True, leave=True)
    try:
        if todo:
            (out / PARTIAL).mkdir(exist_ok=True)
        for result in runner.results(tasks):
            scenario = by_id[result['id']]
            if result['status'] == 'done':
                sidecars[scenario.id] = _store(out, scenario, result)
                summary.made += 1
                summary.simulated_s += scenario.duration
                bar.update(1)
            elif result['status'] == 'failed':
                summary.failed.append((scenario.id, result['error']))
                bar.update(1)
            else:       # interrupted: its half-written bag is of no use
                shutil.rmtree(out / PARTIAL / scenario.id, ignore_errors=True)
            if should_stop is not None and should_stop():
                runner.stop()
    finally:
        runner.close()
        bar.close()
    summary.interrupted = len(sidecars) + len(summary.failed) < len(grid.scenarios)
    if len(sidecars) == len(grid.scenarios):
        rows = [manifest_row(grid, s, sidecars[s.id]) for s in grid.scenarios]
        summary.manifest = write_manifest(out, grid, rows)
        partial = out / PARTIAL
        if partial.exists() and not any(partial.iterdir()):
            partial.rmdir()
    summary.wall_s = time.perf_counter() - wall0
    return summary


__all__ = ['MANIFEST_PARQUET', 'DatasetError', 'DatasetSummary', 'environment', 'generate',
           'prepare_output']
