# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Replay schedule: rate, as fast as possible, start offset, topic selection, remapping."""

from __future__ import annotations

from bag_helpers import PLAY_SPEED as SPEED
from bag_helpers import accel_cdr, batch_time, float64_cdr, playback_bag
import pytest

from bearing_sim_ros.bag.playback import PlaybackOptions, parse_remaps, schedule
from bearing_sim_ros.bag.reader import BagReader


@pytest.fixture(scope='module')
def reader(tmp_path_factory):
    path = tmp_path_factory.mktemp('play') / 'bag'
    playback_bag(path)
    return BagReader(path)


def test_recorded_timing_times_rate(reader):
    normal = list(schedule(reader, PlaybackOptions()))
    fast = list(schedule(reader, PlaybackOptions(rate=4.0)))
    assert len(normal) == 40
    assert [m.due_ns for m in normal[:4]] == [0, 5_000_000, 100_000_000, 105_000_000]
    assert [4 * m.due_ns for m in fast] == pytest.approx([m.due_ns for m in normal], abs=4)
    assert [m.data for m in fast] == [m.data for m in normal]
    afap = list(schedule(reader, PlaybackOptions(as_fast_as_possible=True)))
    assert {m.due_ns for m in afap} == {0} and len(afap) == 40


def test_start_offset_skips_the_beginning(reader):
    items = list(schedule(reader, PlaybackOptions(start_offset=1.0)))
    assert items[0].log_time == batch_time(10) and items[0].due_ns == 0
    assert len(items) == 20
    assert items[0].data == accel_cdr(10)


def test_topic_selection_and_remap(reader):
    options = PlaybackOptions(topics=(SPEED,), remap=parse_remaps([f'{SPEED}:=/other/speed']))
    items = list(schedule(reader, options))
    assert {m.topic for m in items} == {'/other/speed'}
    assert [m.data for m in items] == [float64_cdr(k) for k in range(20)]
    with pytest.raises(ValueError, match='not in the bag: /nope'):
        list(schedule(reader, PlaybackOptions(topics=('/nope',))))
    with pytest.raises(ValueError, match='remap sources not in the bag'):
        list(schedule(reader, PlaybackOptions(remap={'/x': '/y'})))
    with pytest.raises(ValueError, match='form /recorded/topic:=/new/topic'):
        parse_remaps(['/a=/b'])
    with pytest.raises(ValueError, match='rate must be > 0'):
        PlaybackOptions(rate=0)
