# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Glue shared by the recorder and replay nodes: QoS and message types between rclpy and bags."""

from __future__ import annotations

import importlib

from rclpy.duration import Duration
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from ..bag import qos as bagqos
from ..bag.msgdefs import split_type
from ..bag.qos import INFINITE_NS


def qos_from_rclpy(profile: QoSProfile) -> bagqos.QosProfile:
    """Convert an rclpy profile (e.g. a discovered publisher's offer) to a bag profile."""
    def ns(duration: Duration) -> int:
        return min(int(duration.nanoseconds), INFINITE_NS)

    return bagqos.QosProfile(
        history=int(profile.history), depth=int(profile.depth),
        reliability=int(profile.reliability), durability=int(profile.durability),
        deadline_ns=ns(profile.deadline), lifespan_ns=ns(profile.lifespan),
        liveliness=int(profile.liveliness),
        liveliness_lease_duration_ns=ns(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


def qos_to_rclpy(profile: bagqos.QosProfile) -> QoSProfile:
    """Convert a bag profile to an rclpy one (keep_last, finite durations only)."""
    kwargs = {}
    for field, value in (('deadline', profile.deadline_ns), ('lifespan', profile.lifespan_ns),
                         ('liveliness_lease_duration', profile.liveliness_lease_duration_ns)):
        if 0 < value < INFINITE_NS:
            kwargs[field] = Duration(nanoseconds=value)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(1, profile.depth),
        reliability=ReliabilityPolicy(profile.reliability),
        durability=DurabilityPolicy(profile.durability),
        liveliness=LivelinessPolicy(profile.liveliness), **kwargs)


def import_message(type_name: str):
    """Return the Python message class of ``pkg/msg/Name``.

    Raises
    ------
    ImportError
        If the interface package is not installed.
    """
    pkg, ns, name = split_type(type_name)
    module = importlib.import_module(f'{pkg}.{ns}')
    try:
        return getattr(module, name)
    except AttributeError:
        raise ImportError(f'{pkg}.{ns} has no type {name}') from None


def string_array(node: Node, name: str) -> list[str]:
    """Value of a STRING_ARRAY parameter declared without default ([] if unset)."""
    try:
        return list(node.get_parameter(name).value or [])
    except ParameterUninitializedException:
        return []
