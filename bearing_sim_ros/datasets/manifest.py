# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A dataset's records on disk: the resolved grid, one sidecar per bag, the manifest.

Layout of a dataset directory (docs/DATASETS.md)::

    DIR/dataset.json             the grid as resolved (fingerprint, scenarios), written first
    DIR/bags/<id>/               one rosbag2 MCAP bag per scenario: metadata.yaml, <id>_0.mcap
    DIR/bags/<id>.json           sidecar: the bag's files with size and SHA-256, its truth
    DIR/.partial/<id>/           a bag being written (moved to bags/ once complete)
    DIR/manifest.csv, .parquet   one row per scenario, written when every scenario is done

A scenario is done when its sidecar exists, every file it lists has that size and SHA-256,
and the bag opens (:class:`~bearing_sim_ros.bag.reader.BagReader` checks every chunk).
Every file is written under a temporary name and renamed, so a file that exists is whole.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import csv
import json
import os
from pathlib import Path
from typing import Any

from .grid import Grid, Scenario, scenario_columns
from .scenario import TRUTH_FREQUENCIES, bag_files

DATASET_RECORD = 'dataset.json'
BAGS = 'bags'
PARTIAL = '.partial'
MANIFEST_CSV = 'manifest.csv'
MANIFEST_PARQUET = 'manifest.parquet'

TRUTH_COLUMNS = (*TRUTH_FREQUENCIES, 'cage_slip')
FILE_COLUMNS = ('samples', 'sample_rate', 'bag', 'file', 'bytes', 'sha256')


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename (never half a file)."""
    tmp = path.with_name(f'.{path.name}.tmp')
    with open(tmp, 'wb') as fh:
        fh.write(data)
    os.replace(tmp, path)


def bag_dir(out: Path, scenario_id: str) -> Path:
    """Where the bag of a scenario lives once complete."""
    return out / BAGS / scenario_id


def sidecar_path(out: Path, scenario_id: str) -> Path:
    """Return the path of the sidecar of a scenario's bag."""
    return out / BAGS / f'{scenario_id}.json'


def write_sidecar(out: Path, scenario: Scenario, result: Mapping[str, Any]) -> dict[str, Any]:
    """Record a finished scenario: its parameters, files (size, SHA-256) and truth."""
    record = {'id': scenario.id, 'index': scenario.index, 'values': scenario.values,
              'duration': scenario.duration, 'files': dict(result['files']),
              'truth': dict(result['truth'])}
    write_atomic(sidecar_path(out, scenario.id),
                 json.dumps(record, indent=1, sort_keys=True).encode())
    return record


def verified_sidecar(out: Path, scenario: Scenario) -> dict[str, Any] | None:
    """Return the sidecar of a scenario whose bag is complete and intact, else None.

    Checks: the sidecar reads and names this scenario (same id, parameters and duration);
    the bag directory holds exactly the files it lists, each of the listed size and SHA-256;
    the bag opens and its ground truth reads (every chunk checked).
    """
    from bearing_sim_ros.bag.errors import BagError

    from .scenario import read_truth

    try:
        record = json.loads(sidecar_path(out, scenario.id).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get('id') != scenario.id \
            or record.get('values') != scenario.values \
            or record.get('duration') != scenario.duration:
        return None
    bag = bag_dir(out, scenario.id)
    try:
        files = bag_files(bag)
    except OSError:
        return None
    if {k: list(v) for k, v in files.items()} != record.get('files'):
        return None
    try:
        read_truth(bag)
    except (BagError, ValueError, OSError, KeyError):
        return None
    return record


def mcap_name(files: Mapping[str, Any]) -> str:
    """Return the ``.mcap`` file of a bag's file list (a dataset bag is never split)."""
    names = [n for n in files if n.endswith('.mcap')]
    if len(names) != 1:
        raise ValueError(f'expected one .mcap file, found {names}')
    return names[0]


def manifest_columns(grid: Grid) -> list[str]:
    """Every column of the manifest, in order."""
    return (['scenario_id', *scenario_columns(grid), 'duration_s', 'healthy', *TRUTH_COLUMNS,
             *FILE_COLUMNS])


def manifest_row(grid: Grid, scenario: Scenario, record: Mapping[str, Any]) -> dict[str, Any]:
    """One manifest row from a scenario and its sidecar."""
    from bearing_sim_ros.model.params import validate

    params = validate(scenario.values)
    truth = record['truth']
    name = mcap_name(record['files'])
    size, digest = record['files'][name]
    row: dict[str, Any] = {'scenario_id': scenario.id}
    row.update({column: params[column] for column in scenario_columns(grid)})
    row['duration_s'] = scenario.duration
    row['healthy'] = params['defect.location'] == 'none'
    row.update({column: float(truth[column]) for column in TRUTH_COLUMNS})
    row.update(samples=int(truth['samples']), sample_rate=int(truth['sample_rate']),
               bag=f'{BAGS}/{scenario.id}', file=f'{BAGS}/{scenario.id}/{name}',
               bytes=int(size), sha256=digest)
    return row


def write_manifest(out: Path, grid: Grid, rows: Sequence[Mapping[str, Any]]) -> tuple[Path, Path]:
    """Write ``manifest.csv`` and ``manifest.parquet`` (same columns, same values).

    CSV numbers are Python's shortest round-trip text, so both files read back equal.
    """
    import io

    import pyarrow as pa  # type: ignore[import-untyped]
    import pyarrow.parquet as pq  # type: ignore[import-untyped]

    columns = manifest_columns(grid)
    text = io.StringIO()
    writer = csv.writer(text, lineterminator='\n')
    writer.writerow(columns)
    for row in rows:
        writer.writerow([_csv_value(row[c]) for c in columns])
    csv_path, parquet_path = out / MANIFEST_CSV, out / MANIFEST_PARQUET
    write_atomic(csv_path, text.getvalue().encode())
    table = pa.table({c: [row[c] for row in rows] for c in columns})
    buffer = pa.BufferOutputStream()
    pq.write_table(table, buffer)
    write_atomic(parquet_path, buffer.getvalue().to_pybytes())
    return csv_path, parquet_path


def _csv_value(value: Any) -> Any:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return repr(value) if isinstance(value, float) else value


__all__ = ['BAGS', 'DATASET_RECORD', 'MANIFEST_CSV', 'MANIFEST_PARQUET', 'PARTIAL',
           'bag_dir', 'manifest_columns', 'manifest_row', 'sidecar_path', 'verified_sidecar',
           'write_atomic', 'write_manifest', 'write_sidecar']
