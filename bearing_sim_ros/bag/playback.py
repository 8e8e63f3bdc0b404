# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""When to send which recorded message: the replay schedule, without ROS.

:func:`schedule` turns a :class:`~.reader.BagReader` and :class:`PlaybackOptions` into
messages with a due time relative to the start of a pass (log-time differences divided by
``rate``, or 0 for as fast as possible), after topic selection, ``start_offset`` and
remapping. The replay node only waits for each due time and publishes the bytes.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field

from .reader import BagReader


@dataclass(frozen=True)
class PlaybackOptions:
    """How to replay a bag.

    Attributes
    ----------
    rate : float
        Speed factor: 2 replays twice as fast as recorded.
    as_fast_as_possible : bool
        Ignore recorded timing; send back to back.
    start_offset : float
        Seconds of the bag (from its first message) to skip.
    topics : tuple of str
        Recorded topic names to replay; empty means all.
    remap : mapping
        Recorded topic name -> published topic name.
    """

    rate: float = 1.0
    as_fast_as_possible: bool = False
    start_offset: float = 0.0
    topics: tuple[str, ...] = ()
    remap: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self):
        if not self.rate > 0:
            raise ValueError(f'rate must be > 0, got {self.rate}')
        if self.start_offset < 0:
            raise ValueError(f'start_offset must be >= 0 s, got {self.start_offset}')


@dataclass(frozen=True)
class Scheduled:
    """A message to send ``due_ns`` after the start of the pass, on topic ``topic``."""

    due_ns: int
    topic: str
    type: str
    data: bytes
    log_time: int


def parse_remaps(items: Iterable[str]) -> dict[str, str]:
    """Parse ``from:=to`` pairs (the ``ros2 bag play --remap`` syntax).

    Raises
    ------
    ValueError
        If an item has no ``:=`` or an empty side.
    """
    remap = {}
    for item in items:
        if not item:
            continue
        src, sep, dst = item.partition(':=')
        if not sep or not src.strip() or not dst.strip():
            raise ValueError(f'remap {item!r} is not of the form /recorded/topic:=/new/topic')
        remap[src.strip()] = dst.strip()
    return remap


def select_topics(reader: BagReader, options: PlaybackOptions) -> dict[str, str]:
    """Map each recorded topic to replay to its output topic.

    Raises
    ------
    ValueError
        If a requested topic or a remap source is not in the bag.
    """
    available = set(reader.topics)
    wanted = list(options.topics) or sorted(available)
    missing = [t for t in wanted if t not in available]
    if missing:
        raise ValueError(f'topics not in the bag: {", ".join(missing)} '
                         f'(the bag has: {", ".join(sorted(available))})')
    unknown = [t for t in options.remap if t not in available]
    if unknown:
        raise ValueError(f'remap sources not in the bag: {", ".join(unknown)}')
    return {t: options.remap.get(t, t) for t in wanted}


def schedule(reader: BagReader, options: PlaybackOptions) -> Iterator[Scheduled]:
    """Yield the messages of one pass over the bag with their due times (non-decreasing)."""
    outputs = select_topics(reader, options)
    first = reader.start_time + int(round(options.start_offset * 1e9))
    for msg in reader.messages(topics=list(outputs), start=first):
        due = 0 if options.as_fast_as_possible \
            else int(round((msg.log_time - first) / options.rate))
        yield Scheduled(due_ns=max(0, due), topic=outputs[msg.topic], type=msg.type,
                        data=msg.data, log_time=msg.log_time)
