# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 name rules for namespaces and topic names, without rclpy.

The rules of rcl's ``rcl_validate_topic_name`` and ``rmw_validate_namespace``: tokens of
letters, digits and underscores that do not start with a digit, separated by single ``/``,
no trailing ``/`` (except the root namespace ``/``). A name we write into a bag must be one
that ``ros2 bag play`` and our ``replay`` can advertise, so it is checked where it is given.
"""

from __future__ import annotations

import re

_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*\Z')


def name_problem(name: str, what: str = 'topic name', absolute: bool = False) -> str | None:
    """Return why ``name`` is not a valid ROS 2 namespace or topic name, or None if it is.

    Parameters
    ----------
    name : str
        The name, e.g. ``/line3/pump7`` or ``vibration/accel``.
    what : str
        ``'namespace'`` accepts the root ``/``; anything else is a topic name.
    absolute : bool
        Require a leading ``/``.
    """
    if not isinstance(name, str) or not name:
        return f'{what} must not be empty'
    if what == 'namespace' and name == '/':
        return None
    if absolute and not name.startswith('/'):
        return f'{what} {name!r} must start with "/"'
    if name.endswith('/'):
        return f'{what} {name!r} must not end with "/"'
    body = name[1:] if name.startswith('/') else name
    for token in body.split('/'):
        if not token:
            return f'{what} {name!r} must not contain "//"'
        if not _TOKEN.match(token):
            return (f'{what} {name!r}: {token!r} is not a valid name token (letters, digits '
                    'and _, not starting with a digit)')
    return None


def check_namespace(namespace: str) -> str:
    """Return ``namespace`` if it is a valid absolute ROS 2 namespace; raise ValueError if not."""
    problem = name_problem(namespace, 'namespace', absolute=True)
    if problem:
        raise ValueError(problem)
    return namespace
