# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""QoS of the stream topics: reliable publishers, consumers that take any publisher.

ROS drivers publish reliable and consumers subscribe with the sensor-data profile
(best-effort), which matches every publisher. Our analyzer needs more than that from a
reliable source: its keep-all reliable queue is what lets ``replay`` pace a fast playback to
the analysis (an acknowledgement means "in the analyzer's queue") and repairs a short outage
from the publisher's history. So a consumer here subscribes reliable first and falls back to
the sensor-data profile (depth 100) as soon as a best-effort publisher shows up, the way
rosbag2's recorder adapts to the offered QoS; a user's ``qos_overrides`` pin the profile.

Every stream publisher and subscription takes ``qos_overrides.<topic>.<publisher|subscription>.
{history,depth,reliability}`` from a params file (rclpy's ``QoSOverridingOptions``).
:func:`check_overrides` refuses a bad one in one line before rclpy sees it: rclpy raises
``InvalidParameterTypeException`` for a number where a policy name goes, and rcl dumps its
error state for a negative depth.
"""

from __future__ import annotations

from collections.abc import Callable
import copy
from typing import Any

from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo, SubscriptionEventCallbacks
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSPolicyKind,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions

from ..interface.messages import SENSOR_DATA_DEPTH
from .descriptors import NodeParameterError


def sensor_data(depth: int = SENSOR_DATA_DEPTH) -> QoSProfile:
    """Return ROS's sensor-data profile (best-effort, volatile, keep-last) with ``depth``."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def overridable() -> QoSOverridingOptions:
    """History, depth and reliability overridable from parameters (rclpy's defaults)."""
    return QoSOverridingOptions.with_default_policies()


POLICY_NAMES = {'history': ('keep_last', 'keep_all', 'system_default'),
                'reliability': ('reliable', 'best_effort', 'system_default', 'best_available')}
"""The values a ``qos_overrides`` policy takes (rclpy's enum names, in any case)."""

MAX_DEPTH = 2**31 - 1
"""Largest history depth: DDS holds it in a 32-bit signed integer (rclpy refuses more)."""


def _prefix(node: Node, topic: str, entity: str) -> str:
    return f'qos_overrides.{node.resolve_topic_name(topic)}.{entity}.'


def _overridden(node: Node, topic: str, entity: str) -> bool:
    prefix = _prefix(node, topic, entity)
    return any(name.startswith(prefix) for name in node._parameter_overrides)


def check_overrides(node: Node, topic: str, entity: str, qos: QoSProfile | int) -> None:
    """Refuse the ``qos_overrides`` given for one publisher or subscription that rclpy cannot use.

    ``history`` and ``reliability`` take a policy name (:data:`POLICY_NAMES`); ``depth`` an
    integer in [1, :data:`MAX_DEPTH`] samples, or [0, :data:`MAX_DEPTH`] with history
    ``keep_all``, which keeps every sample and does not use the depth. Other policies are not
    overridable (rclpy would ignore them silently).

    Parameters
    ----------
    node : rclpy.node.Node
    topic : str
        The entity's topic (relative names resolve in the node's namespace).
    entity : str
        ``publisher`` or ``subscription``.
    qos : rclpy.qos.QoSProfile or int
        The profile the entity is created with (an int: keep-last of that depth).

    Raises
    ------
    NodeParameterError
        One line naming the parameter and what it takes.
    """
    prefix = _prefix(node, topic, entity)
    given = {name[len(prefix):]: param for name, param in node._parameter_overrides.items()
             if name.startswith(prefix)}

    def refuse(policy: str, why: str) -> NodeParameterError:
        return NodeParameterError(f'{node.get_name()}: invalid parameter {prefix}{policy}: '
                                  f'{why}')

    history = qos.history if isinstance(qos, QoSProfile) else HistoryPolicy.KEEP_LAST
    for policy, param in given.items():
        if policy in POLICY_NAMES:
            names = POLICY_NAMES[policy]
            if param.type_ != Parameter.Type.STRING or param.value.lower() not in names:
                raise refuse(policy, f'{param.value!r} is not one of '
                                     f'{", ".join(repr(n) for n in names)}')
            if policy == 'history':
                history = HistoryPolicy[param.value.upper()]
        elif policy != 'depth':
            raise refuse(policy, f'{policy} cannot be overridden (history, depth, reliability '
                                 'can)')
    if 'depth' in given:
        depth = given['depth']
        low, note = ((0, ' (with history keep_all the depth is not used)')
                     if history == HistoryPolicy.KEEP_ALL else
                     (1, ' (the samples kept with history keep_last; with keep_all it is not '
                         'used)'))
        allowed = f'int in [{low}, {MAX_DEPTH}]'
        if depth.type_ != Parameter.Type.INTEGER:
            raise refuse('depth', f'{depth.value!r} is not an integer ({allowed}){note}')
        if not low <= depth.value <= MAX_DEPTH:
            raise refuse('depth', f'{depth.value!r} is out of range: {allowed}{note}')


def _entity_topics(node: Node) -> set[str]:
    """Return the (resolved) topics of the node's publishers and subscriptions."""
    return ({p.topic_name for p in node.publishers}
            | {s.topic_name for s in node.subscriptions})


def unused_overrides(node: Node) -> list[str]:
    """Return the ``qos_overrides`` given to ``node`` for topics it has no entity on.

    rclpy reads an override only when it creates the publisher or subscription it names, so
    one for a misspelt topic (``/vibration/acel``) would be ignored without a word. An
    override for the other kind of entity on a topic the node has (a subscription override
    in a ``/**`` file shared with the publisher) is not counted: it serves another node.
    """
    topics = _entity_topics(node)
    unused = []
    for name in sorted(node._parameter_overrides):
        if not name.startswith('qos_overrides.'):
            continue
        topic, _, _ = name[len('qos_overrides.'):].rpartition('.')
        topic, _, _ = topic.rpartition('.')
        if topic not in topics:
            unused.append(name)
    return unused


def warn_unused_overrides(node: Node) -> None:
    """Log one warning naming the ``qos_overrides`` of :func:`unused_overrides`, if any."""
    unused = unused_overrides(node)
    if unused:
        have = ', '.join(sorted(_entity_topics(node)))
        node.get_logger().warning(f'ignored, no such topic on this node: {", ".join(unused)} '
                                  f'(its topics: {have})')


def create_stream_publisher(node: Node, msg_type: Any, topic: str, qos: QoSProfile | int,
                            **kwargs):
    """``node.create_publisher`` with QoS overrides; a bad override is a one-line error.

    ``kwargs`` go to ``create_publisher`` (e.g. ``event_callbacks``).
    """
    check_overrides(node, topic, 'publisher', qos)
    try:
        # A copy: rclpy writes the overrides into the profile it is given.
        return node.create_publisher(msg_type, topic, copy.copy(qos),
                                     qos_overriding_options=overridable(), **kwargs)
    except (InvalidQosOverridesError, ParameterException, RuntimeError, TypeError,
            ValueError) as err:
        raise NodeParameterError(f'{node.get_name()}: invalid QoS override for {topic}: '
                                 f'{" ".join(str(err).split())}') from None


class AdaptiveSubscription:
    """Subscribe reliable; from the first best-effort publisher on, the sensor-data profile.

    A best-effort publisher cannot serve a reliable subscription (DDS calls it incompatible and
    delivers nothing); the sensor-data profile matches both kinds. The switch is made once,
    on the subscription's incompatible-QoS event, and logged. Overrides given for the
    subscription (``qos_overrides.<topic>.subscription.*``) are the user's choice and are kept:
    then an incompatible publisher is only reported.

    Parameters
    ----------
    node : rclpy.node.Node
    msg_type : type
        Message class.
    topic : str
        Topic name (relative names resolve in the node's namespace).
    callback : callable
        Message callback.
    reliable : rclpy.qos.QoSProfile
        Profile used while every publisher is reliable.
    fallback_depth : int
        Depth of the sensor-data profile used after the switch.
    """

    def __init__(self, node: Node, msg_type: Any, topic: str, callback: Callable[[Any], None],
                 reliable: QoSProfile, fallback_depth: int = SENSOR_DATA_DEPTH):
        self._node, self._type, self._topic, self._callback = node, msg_type, topic, callback
        self._fallback_depth = fallback_depth
        self.pinned = _overridden(node, topic, 'subscription')
        self.best_effort = False
        self._reported = False
        check_overrides(node, topic, 'subscription', reliable)
        try:
            self.subscription = node.create_subscription(
                msg_type, topic, callback, copy.copy(reliable),
                qos_overriding_options=overridable(),
                event_callbacks=SubscriptionEventCallbacks(
                    incompatible_qos=self._on_incompatible))
        except (InvalidQosOverridesError, ParameterException, RuntimeError, TypeError,
                ValueError) as err:
            raise NodeParameterError(f'{node.get_name()}: invalid QoS override for {topic}: '
                                     f'{" ".join(str(err).split())}') from None
        self.best_effort = (self.subscription.qos_profile.reliability
                            == ReliabilityPolicy.BEST_EFFORT)

    @property
    def qos_profile(self) -> QoSProfile:
        """The profile of the subscription in use."""
        return self.subscription.qos_profile

    def _on_incompatible(self, info: QoSRequestedIncompatibleQoSInfo) -> None:
        logger = self._node.get_logger()
        policy = QoSPolicyKind(info.last_policy_kind).name.lower()
        if self.pinned or self.best_effort or policy != 'reliability':
            if not self._reported:
                self._reported = True
                logger.warning(f'{self._topic}: a publisher offers a QoS this subscription '
                               f'({"set by qos_overrides, " if self.pinned else ""}'
                               f'{self._describe()}) cannot take ({policy}); it receives '
                               'nothing from that publisher')
            return
        old = self.subscription
        self.subscription = self._node.create_subscription(
            self._type, self._topic, self._callback, sensor_data(self._fallback_depth))
        self._node.destroy_subscription(old)
        self.best_effort = True
        logger.warning(f'{self._topic}: a publisher offers best-effort; subscribing with the '
                       f'sensor-data profile (best-effort, depth {self._fallback_depth}) from '
                       'now on: what the node cannot take in time is lost and shows as a gap '
                       '(set qos_overrides to keep a reliable subscription)')

    def _describe(self) -> str:
        qos = self.subscription.qos_profile
        depth = '' if qos.history == HistoryPolicy.KEEP_ALL else f' {qos.depth}'
        return f'{qos.reliability.name.lower()}, {qos.history.name.lower()}{depth}'
