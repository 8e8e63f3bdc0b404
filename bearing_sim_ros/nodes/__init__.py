# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Thin rclpy nodes wiring parameters and topics to the model, dsp and bag libraries."""
