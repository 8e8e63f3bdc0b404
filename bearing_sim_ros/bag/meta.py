# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""rosbag2's bag metadata: ``metadata.yaml`` and the MCAP ``rosbag2`` metadata record.

A Jazzy ``ros2 bag record -s mcap`` writes format version 9: the bag directory holds
``metadata.yaml`` (top key ``rosbag2_bagfile_information``) and each ``.mcap`` file ends with a
metadata record named ``rosbag2`` whose ``serialized_metadata`` is the same mapping as YAML (so a
bare ``.mcap`` file still explains itself to ``ros2 bag info``). This module builds, writes and
reads both.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import os
from pathlib import Path
from typing import Any

import yaml

from .errors import BagFormatError
from .qos import QosProfile, profiles_to_yaml

VERSION = 9
"""rosbag2 bag format version written by Jazzy."""
DEFAULT_ROS_DISTRO = 'jazzy'
"""What ``ros_distro`` says when ``$ROS_DISTRO`` is not set (ROS 2 from PyPI wheels sets no
environment): the distribution the wheels and this package are built for."""


def ros_distro() -> str:
    """Return the running ROS distribution, as rosbag2 writes it: ``$ROS_DISTRO``, else jazzy."""
    import os
    return os.environ.get('ROS_DISTRO') or DEFAULT_ROS_DISTRO

TOP_KEY = 'rosbag2_bagfile_information'
RECORD_NAME = 'rosbag2'


@dataclass
class TopicEntry:
    """One topic of a bag as metadata.yaml lists it."""

    name: str
    type: str
    offered_qos: list[QosProfile] = field(default_factory=list)
    type_hash: str = ''
    serialization_format: str = 'cdr'
    message_count: int = 0


@dataclass
class FileEntry:
    """One storage file of a bag (``files`` in metadata.yaml)."""

    path: str
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0


def bag_info(files: Sequence[FileEntry], topics: Sequence[TopicEntry],
             custom_data: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Return the ``rosbag2_bagfile_information`` mapping (format version 9)."""
    counted = [f for f in files if f.message_count]
    start = min((f.start_ns for f in counted), default=0)
    end = max((f.end_ns for f in counted), default=0)
    return {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': max(0, end - start)},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in files),
        'topics_with_message_count': [
            {'topic_metadata': {
                'name': t.name,
                'type': t.type,
                'serialization_format': t.serialization_format,
                'offered_qos_profiles': profiles_to_yaml(t.offered_qos, VERSION),
                'type_description_hash': t.type_hash,
            }, 'message_count': t.message_count}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [f.path for f in files],
        'files': [
            {'path': f.path,
             'starting_time': {'nanoseconds_since_epoch': f.start_ns if f.message_count else 0},
             'duration': {'nanoseconds': max(0, f.end_ns - f.start_ns)
                          if f.message_count else 0},
             'message_count': f.message_count}
            for f in files],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ros_distro(),
    }


def dump_info(info: Mapping[str, Any]) -> str:
    """YAML text of a ``rosbag2_bagfile_information`` mapping (the ``rosbag2`` record)."""
    return yaml.safe_dump(dict(info), sort_keys=False, default_flow_style=False)


def write_metadata_yaml(directory: Path, info: Mapping[str, Any]) -> Path:
    """Write ``directory/metadata.yaml`` atomically (temp file, fsync, rename).

    Raises
    ------
    OSError
        If it cannot be written; the temp file is removed first, so a full disk leaves no
        partial file behind (an existing metadata.yaml stays as it was).
    """
    path = Path(directory) / 'metadata.yaml'
    tmp = path.with_suffix('.yaml.tmp')
    text = yaml.safe_dump({TOP_KEY: dict(info)}, sort_keys=False, default_flow_style=False)
    try:
        with open(tmp, 'w', encoding='utf-8') as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError:
        tmp.unlink(missing_ok=True)
        raise
    return path


def load_metadata_yaml(directory: Path) -> dict[str, Any]:
    """Read and check ``directory/metadata.yaml``; return the inner mapping.

    Raises
    ------
    BagFormatError
        If the file is not YAML, lacks the rosbag2 keys, or uses a storage other than MCAP.
    """
    path = Path(directory) / 'metadata.yaml'
    try:
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
    except yaml.YAMLError as err:
        raise BagFormatError(f'{path} is not valid YAML: {err}') from None
    except UnicodeDecodeError:
        raise BagFormatError(f'{path} is not a text file') from None
    if not isinstance(data, dict) or not isinstance(data.get(TOP_KEY), dict):
        raise BagFormatError(f'{path} has no {TOP_KEY!r} mapping; it is not rosbag2 metadata')
    info = data[TOP_KEY]
    for key in ('version', 'storage_identifier', 'relative_file_paths',
                'topics_with_message_count'):
        if key not in info:
            raise BagFormatError(f'{path} lacks the key {key!r}')
    files = info['relative_file_paths']
    if not isinstance(files, list) or not all(isinstance(f, str) and f for f in files):
        raise BagFormatError(f'{path}: relative_file_paths must be a list of file names, '
                             f'not {files!r}')
    if not isinstance(info['topics_with_message_count'], list | None):
        raise BagFormatError(f'{path}: topics_with_message_count must be a list, not '
                             f'{info["topics_with_message_count"]!r}')
    storage = info['storage_identifier']
    if storage != 'mcap':
        raise BagFormatError(f'{path}: storage {storage!r} is not supported, only mcap '
                             "(convert with 'ros2 bag convert' to an mcap bag)")
    if info.get('compression_mode') in ('file', 'message') or info.get('compression_format'):
        raise BagFormatError(
            f'{path}: rosbag2 {info.get("compression_mode")} compression '
            f'({info.get("compression_format")}) is not supported; decompress the files '
            '(e.g. ros2 bag convert) or record with MCAP chunk compression instead')
    return info
