# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Glue shared by the recorder and replay nodes: QoS, message types and parameters."""

from __future__ import annotations

import importlib
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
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
from ..interface.schema import ListSpec, ParameterError, Schema
from .descriptors import NodeParameterError, declare, warn_unknown_overrides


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


def declare_string_list(node: Node, spec: ListSpec) -> list[str]:
    """Declare a read-only string-array parameter and return its value.

    A single string (``-p topics:=/a``) is taken as a list of one.

    Raises
    ------
    NodeParameterError
        One line naming the parameter and what it takes (e.g. ``-p topics:=[1, 2]``).
    """
    overrides = node._parameter_overrides    # the -p values until the parameter is declared
    given = overrides.get(spec.name)
    if given is not None and given.type_ == Parameter.Type.STRING:
        overrides[spec.name] = given = Parameter(spec.name, value=[given.value])
    desc = ParameterDescriptor(description=f'{spec.description}; {spec.range_text()}',
                               additional_constraints=spec.range_text(), read_only=True)
    try:
        if spec.default:
            node.declare_parameter(spec.name, list(spec.default), desc)
        else:
            node.declare_parameter(spec.name, Parameter.Type.STRING_ARRAY, desc)
    except (ParameterException, ValueError, TypeError):
        raise NodeParameterError(
            f'{node.get_name()}: invalid parameter {spec.name}: '
            f'{given.value if given is not None else None!r} is not a '
            f'{spec.range_text()} (e.g. -p "{spec.name}:=[/a, /b]")') from None
    return string_array(node, spec.name)


def declare_schema(node: Node, schema: Schema) -> dict[str, Any]:
    """Declare every parameter of ``schema`` read-only; name -> value, checked.

    Integers are taken for doubles (``-p rate:=10``); a value out of range, of another type or
    not a list of strings, or values that break one of the schema's cross-parameter checks
    (e.g. an empty ``bag``), raise :class:`~.descriptors.NodeParameterError`, one line naming
    the parameter and its allowed range. Entries for parameters the node does not have are
    named in one warning (before the checks run).
    """
    values = {}
    for spec in schema:
        values[spec.name] = (declare_string_list(node, spec) if isinstance(spec, ListSpec)
                             else declare(node, spec, read_only=True))
    warn_unknown_overrides(node)
    try:
        schema.validate(values)
    except ParameterError as err:
        raise NodeParameterError(f'{node.get_name()}: invalid parameter {err}') from None
    return values
