# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Replay a rosbag2 MCAP bag: the recorded bytes, with the recorded timing x ``rate``.

Reads a bag of this package, one written by ``ros2 bag record -s mcap``, or a bare ``.mcap``
file (:class:`bearing_sim_ros.bag.reader.BagReader`, which refuses damaged files with a message
saying what is readable) and republishes its topics under their recorded names (or remapped
ones), offering the QoS the recorded publishers offered. Messages are published as the stored
serialized bytes, so header stamps are the recorded ones.

Run::

    ros2 run bearing_sim_ros replay --ros-args -p bag:=run1 -p rate:=2.0 -p loop:=true
"""

from __future__ import annotations

import sys
import time

from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..bag.errors import BagError
from ..bag.playback import PlaybackOptions, parse_remaps, schedule, select_topics
from ..bag.qos import replay_profile
from ..bag.reader import BagReader
from .bag_common import import_message, qos_to_rclpy, string_array
from .runtime import exit_if_help, init_rclpy, stop_on_signals


class Replay(Node):
    """The replay node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('replay', **kwargs)

        def param(name, default, text):
            return self.declare_parameter(name, default, ParameterDescriptor(
                description=text, read_only=True)).value

        path = param('bag', '', 'Bag directory or .mcap file to replay')
        rate = param('rate', 1.0, 'Speed factor (2.0 = twice as fast as recorded)')
        fast = param('as_fast_as_possible', False, 'Ignore the recorded timing')
        self.loop = param('loop', False, 'Start again at the end, until stopped')
        offset = param('start_offset', 0.0, 'Seconds of the bag to skip')
        depth = param('qos_depth', 100, 'History depth of the publishers')
        self.wait_for_subscribers = param(
            'wait_for_subscribers', 0, 'Before starting, wait until every publisher has this '
            'many subscriptions')
        for name, text in (('topics', 'Recorded topics to replay (empty: all)'),
                           ('remap', 'Remappings /recorded/topic:=/new/topic')):
            self.declare_parameter(name, Parameter.Type.STRING_ARRAY,
                                   ParameterDescriptor(description=text, read_only=True))
        if not path:
            raise ValueError('parameter bag is empty: give the bag directory or .mcap file, '
                             'e.g. --ros-args -p bag:=run1')
        self.reader = BagReader(path)
        self.options = PlaybackOptions(rate=float(rate), as_fast_as_possible=bool(fast),
                                       start_offset=float(offset),
                                       topics=tuple(string_array(self, 'topics')),
                                       remap=parse_remaps(string_array(self, 'remap')))
        self.publishers_by_topic = {}
        for recorded, output in select_topics(self.reader, self.options).items():
            info = self.reader.topics[recorded]
            try:
                msg_type = import_message(info.type)
            except (ImportError, ValueError) as err:
                if self.options.topics:
                    raise ValueError(f'cannot replay {recorded}: type {info.type!r} is not '
                                     f'installed ({err})') from None
                self.get_logger().warning(f'skipping {recorded}: type {info.type!r} is not '
                                          f'installed ({err})')
                continue
            qos = qos_to_rclpy(replay_profile(info.offered_qos, int(depth)))
            self.publishers_by_topic[output] = self.create_publisher(msg_type, output, qos)
        if not self.publishers_by_topic:
            raise ValueError(f'nothing to replay from {path}')
        self.options = PlaybackOptions(**{**self.options.__dict__, 'topics': tuple(
            t for t, o in select_topics(self.reader, self.options).items()
            if o in self.publishers_by_topic)})
        self.sent = 0
        self.get_logger().info(
            f'replaying {self.reader.path} ({self.reader.message_count} messages, '
            f'{self.reader.duration / 1e9:.3f} s) on {", ".join(self.publishers_by_topic)}')

    def wait_for_matches(self, executor, stop) -> bool:
        """Spin until every publisher has ``wait_for_subscribers`` subscriptions."""
        last_log = time.monotonic()
        while not stop.is_set():
            counts = {t: p.get_subscription_count() for t, p in self.publishers_by_topic.items()}
            if all(n >= self.wait_for_subscribers for n in counts.values()):
                return True
            if time.monotonic() - last_log > 5.0:
                last_log = time.monotonic()
                self.get_logger().info(f'waiting for subscribers: {counts}')
            executor.spin_once(timeout_sec=0.05)
        return False

    def play(self, executor, stop) -> None:
        """Publish the bag (once, or until stopped with ``loop``)."""
        passes = 0
        while not stop.is_set():
            start = time.monotonic()
            for item in schedule(self.reader, self.options):
                due = start + item.due_ns / 1e9
                while not stop.is_set():
                    remaining = due - time.monotonic()
                    if remaining <= 0:
                        break
                    executor.spin_once(timeout_sec=min(remaining, 0.05))
                if stop.is_set():
                    return
                self.publishers_by_topic[item.topic].publish(item.data)
                self.sent += 1
                if self.options.as_fast_as_possible and self.sent % 64 == 0:
                    executor.spin_once(timeout_sec=0)
            passes += 1
            if not self.loop:
                break
        self.get_logger().info(f'replayed {self.sent} messages in {passes} pass(es)')

    def finish(self, timeout: float = 5.0) -> None:
        """Give reliable subscribers up to ``timeout`` s to acknowledge the last messages."""
        for publisher in self.publishers_by_topic.values():
            publisher.wait_for_all_acked(Duration(seconds=timeout))


def main(args=None) -> int:
    """Replay until the bag ends (or SIGINT/SIGTERM); exit status 2 if the bag is refused."""
    exit_if_help(args, __doc__, 'replay')
    error = init_rclpy(args)
    if error:
        print(error, file=sys.stderr)
        return 2
    stop = stop_on_signals()
    logger = rclpy.logging.get_logger('replay')
    try:
        node = Replay()
    except (BagError, ValueError) as err:
        logger.error(str(err))
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    status = 0
    try:
        if node.wait_for_matches(executor, stop):
            node.play(executor, stop)
            node.finish()
    except BagError as err:
        node.get_logger().error(f'replay stopped after {node.sent} messages: {err}')
        status = 2
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
