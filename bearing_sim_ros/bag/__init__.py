# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Bags and batches: rosbag2 MCAP writing/reading, CWRU .mat import, the accel batch layout.

No rclpy: messages are handled as serialized CDR bytes or as plain decoded objects.
"""
