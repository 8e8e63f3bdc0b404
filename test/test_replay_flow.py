# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Replay flow control without DDS: max_rate in the schedule, the pacer, the delivery account."""

from __future__ import annotations

from bag_helpers import PLAY_ACCEL as ACCEL
from bag_helpers import PLAY_SPEED as SPEED
from bag_helpers import batch_time, playback_bag
import pytest

from bearing_sim_ros.bag.playback import Delivery, Pacer, PlaybackOptions, first_due, schedule
from bearing_sim_ros.bag.reader import BagReader


@pytest.fixture(scope='module')
def reader(tmp_path_factory):
    path = tmp_path_factory.mktemp('flow') / 'bag'
    playback_bag(path)
    return BagReader(path)


def test_max_rate_spaces_each_topic_and_keeps_the_order(reader):
    items = list(schedule(reader, PlaybackOptions(as_fast_as_possible=True, max_rate=50.0)))
    assert len(items) == 40
    dues = [m.due_ns for m in items]
    assert dues == sorted(dues)
    for topic in (ACCEL, SPEED):
        own = [m.due_ns for m in items if m.topic == topic]
        assert own == [k * 20_000_000 for k in range(20)]
    # Slower than recorded (10 Hz): the cap changes nothing.
    timed = list(schedule(reader, PlaybackOptions(max_rate=50.0)))
    assert [m.due_ns for m in timed] == [m.due_ns for m in schedule(reader, PlaybackOptions())]
    with pytest.raises(ValueError, match=r'max_rate must be 0 \(no limit\) or in \[1e-06'):
        PlaybackOptions(max_rate=-1.0)


@pytest.mark.parametrize('max_rate', [1e-300, 5e-324, 1e-7, float('inf'), float('nan')])
def test_a_max_rate_whose_period_is_no_number_is_refused(max_rate):
    """Issue 24 #4: 1 / 1e-300 messages per second overflowed to int (OverflowError)."""
    with pytest.raises(ValueError, match='max_rate must be 0 '):
        PlaybackOptions(max_rate=max_rate)


def test_a_huge_start_offset_schedules_nothing(reader):
    """Issue 24 #4: start_offset 1e300 s overflowed converting to nanoseconds."""
    for offset in (1e300, 1.7e308, 1e10, 3.0):
        assert first_due(reader, PlaybackOptions(start_offset=offset)) is None, offset
    assert len(list(schedule(reader, PlaybackOptions(max_rate=1e-6)))) == 40


def test_first_due_is_none_past_the_end(reader):
    assert first_due(reader, PlaybackOptions()).log_time == batch_time(0)
    assert first_due(reader, PlaybackOptions(start_offset=1.9)).log_time == batch_time(19)
    assert first_due(reader, PlaybackOptions(start_offset=2.0)) is None


def test_pacer_pauses_instead_of_bursting():
    pacer = Pacer(100.0)
    assert pacer.send_at(500_000_000) == pytest.approx(100.5)
    pacer.paused(2.0)                       # waited for acknowledgements
    assert pacer.send_at(500_000_000) == pytest.approx(102.5)
    pacer.sending(500_000_000, now=103.0)   # late: catches up by default
    assert pacer.send_at(600_000_000) == pytest.approx(102.6)
    capped = Pacer(100.0, catch_up=False)
    capped.sending(500_000_000, now=101.0)  # late under max_rate: the rest moves on
    assert capped.send_at(600_000_000) == pytest.approx(101.1)
    capped.sending(600_000_000, now=100.0)  # early: nothing changes
    assert capped.send_at(600_000_000) == pytest.approx(101.1)


def test_delivery_waits_for_acknowledgements_every_window():
    d = Delivery({'/a': True, '/b': False}, window=3)
    d.start('/a', 1)
    d.start('/b', 1)
    for _ in range(3):
        assert not d.must_confirm('/a')
        d.sent('/a')
        d.sent('/b')
    assert d.must_confirm('/a') and not d.must_confirm('/b')   # best effort: never
    assert d.unconfirmed() == ['/a']
    d.confirmed('/a')
    assert not d.must_confirm('/a') and d.unconfirmed() == []
    assert d.published == 6
    assert d.problems() == [] and d.notes() == []
    assert d.summary(1) == ('replayed 6 messages in 1 pass(es): /a 3 (to 1 subscriber), '
                            '/b 3 (to 1 subscriber)')
    with pytest.raises(ValueError, match='window'):
        Delivery({'/a': True}, window=0)


def test_delivery_reports_what_a_subscriber_missed():
    d = Delivery({'/a': True, '/b': True, '/c': True}, window=100)
    for topic, subscribers in (('/a', 2), ('/b', 0), ('/c', 1)):
        d.start(topic, subscribers)
    d.matched('/a', current=2, joined=0, left=0)    # before the first message: nothing
    for _ in range(10):
        for topic in ('/a', '/b', '/c'):
            d.sent(topic)
    d.matched('/a', current=1, joined=0, left=1)
    d.matched('/b', current=1, joined=1, left=0)
    for _ in range(5):
        d.sent('/a')
        d.sent('/c')
    d.not_confirmed('/c', 10.0)
    d.finish()
    d.matched('/c', current=0, joined=0, left=1)    # after the end: no loss
    assert d.problems() == [
        '/a: a subscriber left after 10 of 15 messages (it missed the other 5)',
        '/c: the last 15 messages were not acknowledged by every reliable subscriber within '
        '10 s (a subscriber stalled or is gone)']
    assert d.notes() == ['/b: a subscriber joined after 10 messages (it missed those)']
    assert '/a 15 (to 2 subscribers)' in d.summary(1)


def test_delivery_when_looping_and_when_nobody_listens():
    d = Delivery({'/a': True, '/b': True}, window=100, leaving_is_loss=False)
    d.start('/a', 1)
    d.start('/b', 0)
    d.sent('/a')
    d.sent('/b')
    d.matched('/a', current=0, joined=0, left=1)
    assert d.problems() == []
    assert d.notes() == ['/a: a subscriber left after 1 messages',
                         '/b: no subscriber, its 1 messages reached nobody']
