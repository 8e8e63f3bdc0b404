# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Envelope analysis of bearing vibration: fault frequencies, band selection, detection.

NumPy/SciPy only; no rclpy.
"""
