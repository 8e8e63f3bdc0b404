# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A digest inside each of our MCAP metadata records, because MCAP gives them none.

MCAP protects chunks with a CRC, but metadata records sit outside the chunks and the data
section CRC is optional (the ``mcap`` writer leaves it 0). A damaged byte in the
``bearing_sim.geometry`` record would silently move every fault line of an analysis, so
:class:`~.writer.BagWriter` adds the key ``record_sha256`` to every record it writes (except
rosbag2's own ``rosbag2`` record, which ``ros2 bag`` owns): the SHA-256 of the record's other
keys and values. :class:`~.reader.BagReader` strips it again and remembers which records do
not match. Records without the key (other tools, older bags) are taken as they are.
"""

from __future__ import annotations

from collections.abc import Mapping
import hashlib
import json

DIGEST_KEY = 'record_sha256'


def digest(name: str, record: Mapping[str, str]) -> str:
    """SHA-256 (hex) of a record's name and its keys and values, ``DIGEST_KEY`` excluded."""
    body = {k: v for k, v in record.items() if k != DIGEST_KEY}
    text = json.dumps([name, sorted(body.items())], ensure_ascii=False, separators=(',', ':'))
    return hashlib.sha256(text.encode('utf-8', 'surrogatepass')).hexdigest()


def sealed(name: str, record: Mapping[str, str]) -> dict[str, str]:
    """Return ``record`` with its ``record_sha256`` key (a record already sealed is kept)."""
    out = dict(record)
    if DIGEST_KEY not in out:
        out[DIGEST_KEY] = digest(name, out)
    return out


def unsealed(name: str, record: Mapping[str, str]) -> tuple[dict[str, str], bool | None]:
    """Split a record read from a bag into its data and whether its digest matches.

    Returns
    -------
    data : dict
        The record without ``record_sha256``.
    intact : bool or None
        True if the digest matches, False if it does not (the record is damaged), None if
        the record carries no digest.
    """
    data = {k: v for k, v in record.items() if k != DIGEST_KEY}
    if DIGEST_KEY not in record:
        return data, None
    return data, record[DIGEST_KEY] == digest(name, data)
