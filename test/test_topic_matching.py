# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Which topics the recorder takes and when it subscribes again (bag.topics), without ROS."""

from __future__ import annotations

import pytest

from bearing_sim_ros.bag.qos import QosProfile
from bearing_sim_ros.bag.topics import (
    Ignore,
    Record,
    RecordedTopics,
    TopicSelection,
    absolute_name,
    pattern_problem,
)
from bearing_sim_ros.interface.messages import SIM_TOPIC_TYPES

CONTRACT = {**SIM_TOPIC_TYPES, '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray'}
RELIABLE = QosProfile(reliability=1, durability=2)
BEST_EFFORT = QosProfile(reliability=2, durability=2)
LATCHED = QosProfile(reliability=1, durability=1)
CLOUD = 'sensor_msgs/msg/PointCloud2'


def recorded(patterns=('vibration/', '/diagnostics'), namespace='/line3/pump7', depth=100):
    return RecordedTopics(TopicSelection(patterns, namespace), depth)


@pytest.mark.parametrize('name, namespace, expected', [
    ('vibration/', '/line3/pump7', '/line3/pump7/vibration/'),
    ('vibration/accel', '/', '/vibration/accel'),
    ('/diagnostics', '/line3', '/diagnostics'),
    ('bearing_sim', '/a/', '/a/bearing_sim'),
])
def test_relative_names_are_in_the_namespace(name, namespace, expected):
    assert absolute_name(name, namespace) == expected


@pytest.mark.parametrize('pattern, ok', [
    ('vibration/', True), ('/', True), ('//', True), ('/diagnostics', True),
    ('vibration/accel', True), ('bad ns/', False), ('vibration//accel', False),
    ('1abc', False),
])
def test_a_pattern_is_a_name_or_a_prefix(pattern, ok):
    assert (pattern_problem(pattern) is None) is ok


def test_the_default_selection_takes_the_namespace_and_diagnostics():
    selection = TopicSelection(['vibration/', '/diagnostics'], '/line3/pump7')
    assert selection.patterns == ('/line3/pump7/vibration/', '/diagnostics')
    assert selection.selects('/line3/pump7/vibration/accel')
    assert selection.selects('/line3/pump7/vibration/snr_db/outer')
    assert selection.selects('/diagnostics')
    assert not selection.selects('/line3/pump8/vibration/accel')    # another namespace
    assert not selection.selects('/line3/pump7/vibration')          # the prefix itself
    assert not selection.selects('/line3/pump7/vibrationx/accel')
    assert not selection.selects('/diagnostics_agg')                # a name is exact
    assert not selection.selects('/rosout')


def test_a_prefix_leaves_out_hidden_topics_a_full_name_does_not():
    selection = TopicSelection(['/', '/x/_hidden'], '/')
    assert selection.selects('/rosout') and selection.selects('/a/b/c')
    assert not selection.selects('/_hidden') and not selection.selects('/a/_b/c')
    assert selection.selects('/x/_hidden')


def test_the_contract_topics_subscribed_at_the_start_are_the_selected_ones():
    start = recorded().start(CONTRACT)
    names = [name for name, _, _ in start]
    assert names == ['/line3/pump7/' + rel for rel in SIM_TOPIC_TYPES] + ['/diagnostics']
    for name, type_name, request in start:
        assert type_name == CONTRACT[name.removeprefix('/line3/pump7/')]
        assert request.reliable and not request.transient_local and request.depth == 100
    only_accel = recorded(['vibration/accel'], '/', depth=7).start(CONTRACT)
    assert [(n, r.depth) for n, _, r in only_accel] == [('/vibration/accel', 7)]
    assert recorded(['/other/'], '/').start(CONTRACT) == []


def test_a_new_topic_is_subscribed_as_its_publishers_offer_then_recorded():
    topics = recorded()
    name = '/line3/pump7/vibration/rms'
    assert topics.wants(name) and not topics.waiting(name)
    assert topics.offer(name, ['std_msgs/msg/Float64'], []) is None     # no publisher yet
    decision = topics.offer(name, ['std_msgs/msg/Float64'], [RELIABLE, BEST_EFFORT])
    assert decision == Record('std_msgs/msg/Float64', decision.request, resubscribe=True)
    assert not decision.request.reliable      # one best-effort publisher: best effort for all
    topics.subscribed(name, decision.type, decision.request)
    assert topics.waiting(name) and topics.wants(name)
    topics.hold(name, (b'early', {'log_time': 1}))
    assert topics.recorded(name) == [(b'early', {'log_time': 1})]
    assert not topics.wants(name) and not topics.waiting(name)
    assert topics.offer(name, ['std_msgs/msg/Float64'], [RELIABLE]) is None   # kept as is


def test_a_subscription_matching_the_offer_is_kept_a_changed_one_replaced():
    topics = recorded()
    name = '/line3/pump7/vibration/accel'
    for n, type_name, request in topics.start(CONTRACT):
        topics.subscribed(n, type_name, request)
    topics.hold(name, (b'batch 0', {}))
    same = topics.offer(name, [CLOUD], [RELIABLE])
    assert isinstance(same, Record) and not same.resubscribe
    assert isinstance(topics.offer(name, [CLOUD], [BEST_EFFORT]), Record)
    assert topics.offer(name, [CLOUD], [BEST_EFFORT]).resubscribe      # reliability differs
    assert topics.offer(name, [CLOUD], [LATCHED]).resubscribe          # durability differs
    assert topics.offer(name, ['std_msgs/msg/String'], [RELIABLE]).resubscribe
    topics.subscribed(name, CLOUD, topics.offer(name, [CLOUD], [LATCHED]).request)
    assert topics.get(name).request.transient_local
    assert topics.recorded(name) == [(b'batch 0', {})]     # held across the new subscription


def test_the_stream_topics_start_transient_local_and_diagnostics_volatile():
    from bearing_sim_ros.nodes.recorder import LATCHED_TOPICS
    start = {n: r for n, _, r in recorded().start(CONTRACT, LATCHED_TOPICS)}
    for rel in SIM_TOPIC_TYPES:
        request = start['/line3/pump7/' + rel]
        assert request.reliable and request.transient_local, rel
    assert not start['/diagnostics'].transient_local      # volatile, as ROS publishes it


@pytest.mark.parametrize('offer, resubscribe, transient_local', [
    ([LATCHED], False, True),                  # the sim: its history arrives on the start one
    ([RELIABLE], True, False),                 # a volatile driver: subscribed again, volatile
    ([LATCHED, RELIABLE], True, False),        # mixed: volatile takes both
])
def test_a_transient_local_start_is_kept_for_the_sim_and_replaced_for_a_volatile_offer(
        offer, resubscribe, transient_local):
    name = '/line3/pump7/vibration/accel'
    topics = recorded()
    for n, type_name, request in topics.start(CONTRACT, {'vibration/accel'}):
        topics.subscribed(n, type_name, request)
    topics.hold(name, (b'batch 0', {}))
    decision = topics.offer(name, [CLOUD], offer)
    assert decision == Record(CLOUD, decision.request, resubscribe=resubscribe)
    assert decision.request.transient_local == transient_local and decision.request.reliable
    if resubscribe:
        topics.subscribed(name, CLOUD, decision.request)
    assert topics.recorded(name) == [(b'batch 0', {})]     # held across a new subscription


def test_several_types_on_one_name_are_ignored_for_good():
    topics = recorded()
    name = '/line3/pump7/vibration/x'
    topics.subscribed(name, CLOUD, RELIABLE)
    decision = topics.offer(name, ['std_msgs/msg/Float64', 'std_msgs/msg/String'],
                            [RELIABLE, RELIABLE])
    assert decision == Ignore('it has several types (std_msgs/msg/Float64, '
                              'std_msgs/msg/String)')
    assert topics.ignore(name) is True          # its subscription goes
    assert topics.get(name) is None and not topics.wants(name)
    topics.hold(name, (b'late', {}))            # a message already on its way is dropped
    assert topics.ignore('/line3/pump7/vibration/never_subscribed') is False


def test_a_recorded_topic_keeps_its_subscription_when_ignored():
    topics = recorded()
    name = '/diagnostics'
    topics.subscribed(name, 'diagnostic_msgs/msg/DiagnosticArray', RELIABLE)
    topics.recorded(name)
    assert topics.ignore(name) is False and topics.get(name) is not None


def test_unselected_topics_are_not_wanted():
    topics = recorded()
    assert not topics.wants('/rosout')
    assert not topics.wants('/line3/pump7/vibration/_internal')
