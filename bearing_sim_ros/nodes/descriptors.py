# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ROS parameter descriptors generated from the parameter schemas (``ParamSpec``).

One function for every node, so ``ros2 param describe`` shows the same description, unit,
range and read-only flag that the Python API enforces.
"""

from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from bearing_sim_ros.model.params import ParamSpec


def descriptor(spec: ParamSpec, read_only: bool = False,
               high: float | None = None) -> ParameterDescriptor:
    """Descriptor of ``spec``: description with unit, allowed range, numeric range.

    Parameters
    ----------
    spec : ParamSpec
        The parameter.
    read_only : bool
        Refuse changes after start-up.
    high : float, optional
        Upper bound to publish instead of ``spec.high`` (e.g. a defect narrower than the
        configured ball).
    """
    unit = f' [{spec.unit}]' if spec.unit else ''
    desc = ParameterDescriptor(name=spec.name,
                               description=f'{spec.description}{unit}; {spec.range_text()}',
                               additional_constraints=spec.range_text(), read_only=read_only)
    high = spec.high if high is None else high
    if spec.kind is float and spec.low is not None and high is not None:
        desc.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                        to_value=float(high), step=0.0)]
    elif spec.kind is int and spec.low is not None and high is not None:
        desc.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(high),
                                           step=0)]
    return desc
