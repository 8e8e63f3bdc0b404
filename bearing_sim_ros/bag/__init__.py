# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Bags and batches: rosbag2 MCAP writing/reading, CWRU .mat import, the accel batch layout.

No rclpy: messages are handled as serialized CDR bytes or as plain decoded objects.

Modules (imported on demand, so ``from bearing_sim_ros.bag.layout import ...`` stays cheap):

:mod:`.layout`
    The ``vibration/accel`` / ``envelope_spectrum`` PointCloud2 layout codec.
:mod:`.writer`, :mod:`.reader`
    :class:`~.writer.BagWriter` and :class:`~.reader.BagReader` for rosbag2 bags with MCAP
    storage (what ``ros2 bag record -s mcap`` writes on Jazzy).
:mod:`.integrity`
    Every chunk checked against its index, message index and the statistics, before use.
:mod:`.scan`, :mod:`.recover`
    Reading what survived a killed recorder or a damaged chunk, and making a complete bag again.
:mod:`.playback`
    The replay schedule (rate, offset, topic selection, remapping).
:mod:`.cwru`
    CWRU ``.mat`` files to bags in the DESIGN.md layout.
:mod:`.runinfo`, :mod:`.meta`, :mod:`.qos`, :mod:`.msgdefs`
    The run configuration metadata, rosbag2 metadata, QoS profiles, message definitions.

Command line: ``python -m bearing_sim_ros.bag {info,recover,reindex,import-cwru}``;
docs/BAG.md describes the format.
"""
