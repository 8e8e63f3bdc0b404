# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The replay node over DDS: same bytes and counts; rate, loop, offset, selection, remap."""

from __future__ import annotations

import signal

import pytest
from ros_bag_helpers import NAMESPACE, Source, accel_msg, diagnostics_msg, wait_for_exit

from bearing_sim_ros.bag.qos import QosProfile
from bearing_sim_ros.bag.reader import BagReader
from bearing_sim_ros.bag.writer import BagWriter

pytestmark = pytest.mark.ros

ACCEL = f'{NAMESPACE}/vibration/accel'
SPEED = f'{NAMESPACE}/vibration/shaft_speed'
DIAG = '/diagnostics'
BATCHES = 20
T0 = 1_790_000_000_000_000_000


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """Write a bag as the recorder would, with messages serialized by rclpy."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64
    path = tmp_path_factory.mktemp('replay') / 'bag'
    offered = [QosProfile(history=3, depth=0, reliability=1, durability=2)]
    with BagWriter(path, chunk_size=40_000) as writer:
        writer.add_topic(ACCEL, 'sensor_msgs/msg/PointCloud2', offered)
        writer.add_topic(SPEED, 'std_msgs/msg/Float64', offered)
        writer.add_topic(DIAG, 'diagnostic_msgs/msg/DiagnosticArray', offered)
        for k in range(BATCHES):
            t = T0 + k * 100_000_000
            writer.write(ACCEL, dds(serialize_message(accel_msg(k))), log_time=t)
            writer.write(SPEED, dds(serialize_message(Float64(data=float(k)))), log_time=t + 1)
            writer.write(DIAG, dds(serialize_message(diagnostics_msg(k))), log_time=t + 2)
    return path


def dds(cdr: bytes) -> bytes:
    """Pad to 4 bytes as DDS does on the wire (the recorder stores what DDS delivers)."""
    return cdr + bytes(-len(cdr) % 4)


def recorded(path, topic):
    return [m.data for m in BagReader(path).messages(topics=[topic])]


class Receiver:
    """Raw subscriptions collecting the bytes that arrive on each topic."""

    def __init__(self, ros, topics):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import PointCloud2
        from std_msgs.msg import Float64
        types = {'accel': PointCloud2, 'speed': Float64, 'diagnostics': DiagnosticArray}
        self.ros = ros
        self.node = ros.node('receiver')
        self.got = {t: [] for t in topics}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic in topics:
            kind = next(k for k in types if k in topic)
            self.node.create_subscription(types[kind], topic,
                                          lambda data, t=topic: self.got[t].append(data),
                                          qos, raw=True)

    def count(self):
        return sum(len(v) for v in self.got.values())

    def wait(self, proc, expected, timeout=60.0):
        """Spin until the replay exits and ``expected`` messages arrived (or time out)."""
        self.ros.spin_until(lambda: proc.poll() is not None and self.count() >= expected,
                            timeout)
        self.ros.spin_for(0.2)  # anything beyond ``expected`` would show up now


def start_replay(processes, path, *params):
    args = ['-m', 'bearing_sim_ros.nodes.replay', '--ros-args', '-p', f'bag:={path}',
            '-p', 'wait_for_subscribers:=1']
    for p in params:
        args += ['-p', p]
    return processes.start_python(args, name='replay')


def test_record_then_replay_gives_the_same_bytes(ros, processes, tmp_path):
    out = tmp_path / 'live'
    source = Source(ros)
    rec = processes.start_python(
        ['-m', 'bearing_sim_ros.nodes.recorder', '--ros-args', '-r', f'__ns:={NAMESPACE}',
         '-p', f'output:={out}', '-p', 'discovery_period:=0.2', '-p', 'sim_timeout:=0.5'],
        name='recorder')
    source.wait_matched([source.accel, source.speed, source.diag])
    source.publish(15)
    source.wait_acked([source.accel, source.speed, source.diag])
    assert processes.stop(rec, signal.SIGINT) == 0
    ros.executor.remove_node(source.node)

    receiver = Receiver(ros, [ACCEL, SPEED, DIAG])
    replay = start_replay(processes, out, 'rate:=4.0')
    receiver.wait(replay, 45)
    assert replay.returncode == 0, processes.log_of(replay)
    for topic in (ACCEL, SPEED, DIAG):
        assert receiver.got[topic] == recorded(out, topic)
    assert len(receiver.got[ACCEL]) == 15


def test_rate_and_as_fast_as_possible(ros, processes, bag):
    for params in (['rate:=8.0'], ['as_fast_as_possible:=true']):
        receiver = Receiver(ros, [ACCEL, SPEED, DIAG])
        replay = start_replay(processes, bag, *params)
        receiver.wait(replay, 3 * BATCHES)
        assert replay.returncode == 0, processes.log_of(replay)
        assert {t: len(v) for t, v in receiver.got.items()} == dict.fromkeys(
            (ACCEL, SPEED, DIAG), BATCHES)
        assert receiver.got[ACCEL] == recorded(bag, ACCEL)
        ros.executor.remove_node(receiver.node)
        receiver.node.destroy_node()
        ros.nodes.remove(receiver.node)


def test_topic_selection_and_remap(ros, processes, bag):
    receiver = Receiver(ros, ['/other/accel', SPEED, DIAG])
    replay = start_replay(processes, bag, 'as_fast_as_possible:=true',
                          f'topics:=[{ACCEL}, {SPEED}]', f"remap:=['{ACCEL}:=/other/accel']")
    receiver.wait(replay, 2 * BATCHES)
    assert replay.returncode == 0, processes.log_of(replay)
    assert receiver.got['/other/accel'] == recorded(bag, ACCEL)
    assert receiver.got[SPEED] == recorded(bag, SPEED)
    assert receiver.got[DIAG] == []  # not selected


def test_start_offset(ros, processes, bag):
    receiver = Receiver(ros, [ACCEL, SPEED, DIAG])
    replay = start_replay(processes, bag, 'start_offset:=1.0', 'rate:=10.0')
    receiver.wait(replay, 3 * (BATCHES - 10))
    assert replay.returncode == 0, processes.log_of(replay)
    assert receiver.got[ACCEL] == recorded(bag, ACCEL)[10:]
    assert len(receiver.got[DIAG]) == BATCHES - 10


def test_loop_repeats_the_bag_until_stopped(ros, processes, bag):
    receiver = Receiver(ros, [SPEED])
    replay = start_replay(processes, bag, 'loop:=true', 'rate:=10.0', f'topics:=[{SPEED}]')
    assert ros.spin_until(lambda: len(receiver.got[SPEED]) >= 2 * BATCHES + 3, 60)
    assert replay.poll() is None  # still looping
    assert processes.stop(replay, signal.SIGINT) == 0
    once = recorded(bag, SPEED)
    assert receiver.got[SPEED][:2 * BATCHES] == once + once


@pytest.mark.parametrize('damage', ['truncated', 'garbage'])
def test_damaged_bag_is_refused_without_hanging(processes, bag, tmp_path, damage):
    target = tmp_path / 'bad.mcap'
    data = next(bag.glob('*.mcap')).read_bytes()
    target.write_bytes(data[:len(data) * 2 // 3] if damage == 'truncated'
                       else b'\x00garbage' * 1000)
    replay = start_replay(processes, target)
    assert wait_for_exit(replay, 30) == 2
    log = processes.log_of(replay)
    assert 'Traceback' not in log
    if damage == 'truncated':
        assert 'is truncated' in log and 'messages in' in log and 'bag recover' in log
    else:
        assert 'is not an MCAP file' in log
