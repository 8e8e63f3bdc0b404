# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The recorder's BatchingExecutor: one wait set serves every queued message, none is lost."""

import time

import pytest

from bearing_sim_ros.nodes.runtime import BatchingExecutor

pytestmark = pytest.mark.ros


class CountingExecutor(BatchingExecutor):
    wait_sets = 0

    def _wait_for_ready_callbacks(self, *args, **kwargs):
        self.wait_sets += 1
        yield from super()._wait_for_ready_callbacks(*args, **kwargs)


@pytest.mark.parametrize('raw', [False, True])
def test_every_message_in_order_from_few_wait_sets(raw):
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Int32

    context = rclpy.Context()
    rclpy.init(context=context)
    executor = CountingExecutor(0.1, context=context)
    try:
        node = rclpy.create_node('batching', context=context)
        executor.add_node(node)
        qos = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE)
        got, infos = [], []

        def on_message(msg, info):
            got.append(msg)
            infos.append(info)
        node.create_subscription(Int32, 'numbers', on_message, qos, raw=raw)
        pub = node.create_publisher(Int32, 'numbers', qos)
        deadline = time.monotonic() + 10
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        sent = 500
        executor.wait_sets = 0
        for k in range(sent):
            pub.publish(Int32(data=k))
            if k % 50 == 0:
                executor.spin_once(timeout_sec=0.0)
        deadline = time.monotonic() + 20
        while len(got) < sent and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        # Raw: the CDR bytes, a 4-byte encapsulation header and the little-endian int32.
        values = ([int.from_bytes(m[4:8], 'little') for m in got] if raw
                  else [m.data for m in got])
        assert values == list(range(sent))
        assert all('source_timestamp' in info for info in infos)   # the message info is kept
        # rclpy alone takes one message per subscription and wait set: 500 wait sets.
        assert executor.wait_sets < sent / 10, executor.wait_sets
        node.destroy_node()
    finally:
        executor.shutdown(timeout_sec=2.0)
        rclpy.shutdown(context=context)
