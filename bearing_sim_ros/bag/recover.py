# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Make a complete bag again from files a killed recorder left behind.

After SIGKILL (or a power cut, or a full disk) the last ``.mcap`` file has no summary, no
index and no footer, and ``metadata.yaml`` is missing. :func:`recover` rewrites every such file
from what a linear scan can read (:mod:`.scan`): all schemas, channels, metadata records and the
messages of every complete chunk, in file order, into a new, indexed file of the same name;
the original is kept next to it as ``<name>.mcap.truncated``. It then rebuilds
``metadata.yaml`` from all files (:func:`reindex`). Complete files are not touched.

From the shell::

    python -m bearing_sim_ros.bag recover <bag directory or .mcap file>
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
from pathlib import Path
import re
import struct
import time

from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Header, Message, Metadata, Schema
from mcap.writer import CompressionType, Writer

from .errors import BagFormatError
from .meta import RECORD_NAME, FileEntry, TopicEntry, bag_info, dump_info, write_metadata_yaml
from .qos import parse_profiles
from .scan import MAGIC, ScanReport, iter_records, scan
from .seal import sealed
from .writer import DEFAULT_CHUNK_SIZE, LIBRARY

RECOVERY_RECORD = 'bearing_sim_ros.recovery'


@dataclass
class RecoveryReport:
    """What :func:`recover` did.

    Attributes
    ----------
    path : Path
        The bag directory or file.
    recovered : list of ScanReport
        Files that were rewritten, with what was readable in them.
    intact : list of Path
        Files that were complete already.
    metadata_yaml : Path or None
        The rebuilt metadata.yaml (None for a bare file).
    """

    path: Path
    recovered: list[ScanReport] = field(default_factory=list)
    intact: list[Path] = field(default_factory=list)
    metadata_yaml: Path | None = None

    @property
    def messages_recovered(self) -> int:
        """Messages saved from the damaged files."""
        return sum(r.messages for r in self.recovered)

    def describe(self) -> str:
        """Human-readable summary, one line per file."""
        lines = []
        for r in self.recovered:
            lines.append(f'recovered {r.path.name}: {r.describe()} (stopped because: '
                         f'{r.error}); original kept as {r.path.name}.truncated')
        for p in self.intact:
            lines.append(f'{p.name} was complete, left as is')
        if self.metadata_yaml:
            lines.append(f'wrote {self.metadata_yaml}')
        return '\n'.join(lines)


def _mcap_files(directory: Path) -> list[Path]:
    def key(p: Path):
        return [int(s) if s.isdigit() else s for s in re.split(r'(\d+)', p.name)]
    return sorted(directory.glob('*.mcap'), key=key)


def _is_complete(path: Path) -> bool:
    size = path.stat().st_size
    with open(path, 'rb') as fh:
        if fh.read(len(MAGIC)) != MAGIC:
            return False
        fh.seek(max(0, size - len(MAGIC)))
        if fh.read(len(MAGIC)) != MAGIC:
            return False
    try:
        with open(path, 'rb') as fh:
            return SeekingReader(fh, record_size_limit=size).get_summary() is not None
    except Exception:  # noqa: BLE001 - any failure means "not complete"
        return False


def rewrite(path: Path, compression: str = 'zstd') -> ScanReport:
    """Rewrite one damaged ``.mcap`` file in place from its readable part; keep the original.

    Returns
    -------
    ScanReport
        What was readable (and therefore is now in the rewritten file).

    Raises
    ------
    BagFormatError
        If the file is not MCAP at all (nothing to recover).
    """
    path = Path(path)
    report = ScanReport(path=path)
    tmp = path.with_name(path.name + '.recovering')
    comp = CompressionType.ZSTD if compression == 'zstd' else CompressionType.NONE
    schema_map: dict[int, int] = {}
    schema_names: dict[int, str] = {}
    channel_map: dict[int, int] = {}
    pending_channels: dict[int, Channel] = {}
    profile = 'ros2'
    with open(tmp, 'wb') as out:
        writer = None
        for record in iter_records(path, report):
            if writer is None:
                if isinstance(record, Header):
                    profile = record.profile or profile
                writer = Writer(out, chunk_size=DEFAULT_CHUNK_SIZE, compression=comp)
                writer.start(profile=profile, library=f'{LIBRARY} (recovered)')
                if isinstance(record, Header):
                    continue
            if isinstance(record, Schema):
                if record.id not in schema_map:
                    schema_names[record.id] = record.name
                    schema_map[record.id] = writer.register_schema(
                        name=record.name, encoding=record.encoding, data=record.data)
            elif isinstance(record, Channel):
                if record.id not in channel_map:
                    pending_channels[record.id] = record
            elif isinstance(record, Message):
                new_id = channel_map.get(record.channel_id)
                if new_id is None:
                    channel = pending_channels.get(record.channel_id)
                    if channel is None:
                        continue  # its channel record was in the lost part
                    new_id = writer.register_channel(
                        topic=channel.topic, message_encoding=channel.message_encoding,
                        schema_id=schema_map.get(channel.schema_id, 0),
                        metadata=dict(channel.metadata))
                    channel_map[record.channel_id] = new_id
                writer.add_message(channel_id=new_id, log_time=record.log_time,
                                   data=record.data, publish_time=record.publish_time,
                                   sequence=record.sequence)
            elif isinstance(record, Metadata) and record.name != RECORD_NAME:
                writer.add_metadata(record.name, dict(record.metadata))
        if writer is None:
            tmp.unlink(missing_ok=True)
            raise BagFormatError(f'nothing to recover in {path}: {report.error}')
        for old_id, channel in pending_channels.items():
            if old_id not in channel_map:  # topics without messages stay listed
                channel_map[old_id] = writer.register_channel(
                    topic=channel.topic, message_encoding=channel.message_encoding,
                    schema_id=schema_map.get(channel.schema_id, 0),
                    metadata=dict(channel.metadata))
        topics = []
        for channel in pending_channels.values():
            try:
                qos = parse_profiles(channel.metadata.get('offered_qos_profiles'))
            except ValueError:
                qos = []
            topics.append(TopicEntry(
                name=channel.topic, type=schema_names.get(channel.schema_id, ''),
                offered_qos=qos, type_hash=channel.metadata.get('topic_type_hash', ''),
                serialization_format=channel.message_encoding,
                message_count=report.topic_counts.get(channel.topic, 0)))
        entry = FileEntry(path=path.name, start_ns=report.start_ns or 0,
                          end_ns=report.end_ns or 0, message_count=report.messages)
        writer.add_metadata(RECORD_NAME, {'serialized_metadata':
                                          dump_info(bag_info([entry], topics))})
        writer.add_metadata(RECOVERY_RECORD, sealed(RECOVERY_RECORD, {
            'recovered_at_ns': str(time.time_ns()),
            'original_bytes': str(report.size),
            'readable_bytes': str(report.good_bytes),
            'messages': str(report.messages),
            'stopped_because': str(report.error),
        }))
        writer.finish()
        out.flush()
        os.fsync(out.fileno())
    os.replace(path, path.with_name(path.name + '.truncated'))
    os.replace(tmp, path)
    return report


def _file_topics(path: Path) -> tuple[FileEntry, dict[str, TopicEntry], list]:
    with open(path, 'rb') as fh:
        reader = SeekingReader(fh, record_size_limit=path.stat().st_size)
        summary = reader.get_summary()
        try:
            metadata = [(m.name, dict(m.metadata)) for m in reader.iter_metadata()]
        except (McapError, ValueError, EOFError, struct.error) as err:
            raise BagFormatError(f'{path} has a damaged metadata record ({err}); its summary '
                                 'is intact, so it cannot be rewritten from a scan') from None
    stats = summary.statistics
    entry = FileEntry(path=path.name, start_ns=stats.message_start_time,
                      end_ns=stats.message_end_time, message_count=stats.message_count)
    topics = {}
    for channel_id, channel in summary.channels.items():
        schema = summary.schemas.get(channel.schema_id)
        try:
            qos = parse_profiles(channel.metadata.get('offered_qos_profiles'))
        except ValueError:
            qos = []
        topics[channel.topic] = TopicEntry(
            name=channel.topic, type=schema.name if schema else '', offered_qos=qos,
            type_hash=channel.metadata.get('topic_type_hash', ''),
            serialization_format=channel.message_encoding,
            message_count=stats.channel_message_counts.get(channel_id, 0))
    return entry, topics, metadata


def reindex(directory: Path) -> Path:
    """Rebuild ``metadata.yaml`` of a bag directory from its (complete) ``.mcap`` files.

    Raises
    ------
    BagFormatError
        If the directory holds no ``.mcap`` file or one of them is not complete (run
        :func:`recover` first).
    """
    directory = Path(directory)
    files = _mcap_files(directory)
    if not files:
        raise BagFormatError(f'{directory} holds no .mcap files')
    entries, topics, custom = [], {}, {}
    for path in files:
        if not _is_complete(path):
            raise BagFormatError(f'{path} is not complete; run: python -m bearing_sim_ros.bag '
                                 f'recover {directory}')
        entry, file_topics, metadata = _file_topics(path)
        entries.append(entry)
        for name, t in file_topics.items():
            if name in topics:
                topics[name].message_count += t.message_count
            else:
                topics[name] = t
        for name, data in metadata:
            if name == RECORD_NAME:
                custom.update(_custom_data(data))
    return write_metadata_yaml(directory, bag_info(entries, list(topics.values()),
                                                   custom or None))


def _custom_data(record: dict[str, str]) -> dict[str, str]:
    import yaml
    try:
        info = yaml.safe_load(record.get('serialized_metadata', '')) or {}
        return dict(info.get('custom_data') or {})
    except (yaml.YAMLError, AttributeError, TypeError, ValueError):
        return {}


def recover(path: os.PathLike | str) -> RecoveryReport:
    """Recover a bag directory (every damaged file, then metadata.yaml) or one ``.mcap``.

    Raises
    ------
    BagFormatError
        If there is nothing MCAP to recover.
    """
    path = Path(path)
    report = RecoveryReport(path=path)
    if path.is_file():
        files = [path]
    elif path.is_dir():
        files = _mcap_files(path)
        if not files:
            raise BagFormatError(f'{path} holds no .mcap files; nothing to recover')
    else:
        raise BagFormatError(f'{path} does not exist')
    for file in files:
        if _is_complete(file):
            report.intact.append(file)
        else:
            report.recovered.append(rewrite(file))
    if path.is_dir():
        report.metadata_yaml = reindex(path)
    return report


__all__ = ['RecoveryReport', 'recover', 'reindex', 'rewrite', 'scan']
