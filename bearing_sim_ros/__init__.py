# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""bearing_sim_ros: a virtual vibration sensor for a ball bearing with a local defect.

Sub-packages: :mod:`~bearing_sim_ros.model` (physics), :mod:`~bearing_sim_ros.dsp` (envelope
analysis), :mod:`~bearing_sim_ros.bag` (rosbag2 MCAP, CWRU import, the accel batch layout) and
:mod:`~bearing_sim_ros.nodes` (thin rclpy nodes). Only ``nodes`` imports rclpy.
"""

__version__ = '0.1.0'
