# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Record topics into a rosbag2 MCAP bag, with the run's configuration as metadata.

Subscribes to every topic matching ``topics`` (default: everything under ``vibration/`` in the
node's namespace, and ``/diagnostics``), found by periodic discovery, as raw CDR bytes, and
writes them with :class:`bearing_sim_ros.bag.writer.BagWriter`. The ``bearing_sim`` node's
parameters are read once it is available and stored as MCAP metadata (see
:mod:`bearing_sim_ros.bag.runinfo`); live changes are appended as they happen, and a sim
restarted under the same name is read and stored again.

Ctrl-C or SIGTERM finishes the bag (last chunk, index, metadata.yaml). After SIGKILL, run
``python -m bearing_sim_ros.bag recover <bag>``.

Run::

    ros2 run bearing_sim_ros recorder --ros-args -r __ns:=/line3/pump7 -p output:=run1
"""

from __future__ import annotations

from datetime import datetime
from functools import partial
import os
import sys
import time

from rcl_interfaces.msg import ParameterDescriptor, ParameterEvent
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_parameter_events

from ..bag import runinfo
from ..bag.errors import BagWriteError
from ..bag.qos import request_profile
from ..bag.writer import BagWriter
from .bag_common import import_message, qos_from_rclpy, qos_to_rclpy
from .runtime import exit_if_help, init_rclpy, stop_on_signals


def _absolute(pattern: str, namespace: str) -> str:
    if pattern.startswith('/'):
        return pattern
    return namespace.rstrip('/') + '/' + pattern


class Recorder(Node):
    """The recorder node; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        stamp = datetime.now().strftime('%Y_%m_%d-%H_%M_%S')
        p = {name: self.declare_parameter(name, default, ParameterDescriptor(
            description=text, read_only=True)).value for name, default, text in (
            ('output', f'bearing_sim_{stamp}', 'Bag directory to create'),
            ('topics', ['vibration/', '/diagnostics'],
             "Topics to record; a name ending in '/' is a prefix; relative names are in "
             "the node's namespace"),
            ('discovery_period', 1.0, 'Seconds between looks for new topics'),
            ('sim_node', 'bearing_sim', 'Node whose parameters go into the metadata'),
            ('sim_timeout', 5.0, 'Seconds to wait for the sim node before noting its absence'),
            ('compression', 'zstd', 'Chunk compression: zstd, lz4 or none'),
            ('chunk_size', 1024 * 1024, 'Uncompressed bytes per chunk'),
            ('chunk_interval', 1.0, 'Seconds after which a chunk is written anyway (bounds '
             'the loss after a hard kill)'),
            ('max_bag_size', 0, 'Split into a new file after this many bytes (0: never)'),
            ('max_bag_duration', 0.0, 'Split after this many seconds (0: never)'),
            ('qos_depth', 100, 'History depth of the subscriptions'),
            ('fsync', False, 'fsync every chunk (survives power loss; slower)'),
        )}
        self.topic_patterns = [_absolute(t, self.get_namespace()) for t in p['topics']]
        self.discovery_period = float(p['discovery_period'])
        self.qos_depth = int(p['qos_depth'])
        self.sim_timeout = float(p['sim_timeout'])
        self.failed: str | None = None
        self.received = 0
        self._subs = {}
        self._ignored: set[str] = set()
        self.bag = BagWriter(p['output'], compression=p['compression'],
                             chunk_size=p['chunk_size'], chunk_interval=p['chunk_interval'],
                             max_file_size=p['max_bag_size'],
                             max_file_duration=p['max_bag_duration'], fsync=p['fsync'],
                             custom_data={'bearing_sim_ros.source': 'recorder'})
        self.bag.open()
        self.bag.add_metadata(runinfo.RUN, runinfo.run_record(
            'recorder', recorder=self.get_fully_qualified_name(),
            namespace=self.get_namespace(), topics=self.topic_patterns,
            ros_distro=os.environ.get('ROS_DISTRO', 'jazzy'),
            rmw_implementation=rclpy.get_rmw_implementation_identifier(),
            ros_domain_id=os.environ.get('ROS_DOMAIN_ID', '0')))
        self.sim_name = _absolute(p['sim_node'], self.get_namespace())
        self._sim = AsyncParameterClient(self, self.sim_name)
        self._sim_state = 'waiting'
        self._sim_since = time.monotonic()
        self._sim_seen: set[bytes] = set()
        self.create_subscription(ParameterEvent, '/parameter_events', self._on_parameter_event,
                                 qos_profile_parameter_events)
        self.create_timer(self.discovery_period, self._discover)
        self.create_timer(0.1, self._flush)
        self.get_logger().info(f'recording {", ".join(self.topic_patterns)} into '
                               f'{self.bag.path}')
        self._discover()

    # -- topics -----------------------------------------------------------------------------

    def _selected(self, topic: str) -> bool:
        for pattern in self.topic_patterns:
            if pattern.endswith('/'):
                rest = topic[len(pattern):]
                if topic.startswith(pattern) and '/_' not in '/' + rest:
                    return True
            elif topic == pattern:
                return True
        return False

    def _discover(self) -> None:
        self._query_sim()
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in self._ignored or not self._selected(name):
                continue
            publishers = self.get_publishers_info_by_topic(name)
            if not publishers:
                continue
            if len(types) != 1:
                self._ignore(name, f'it has several types ({", ".join(types)})')
                continue
            try:
                msg_type = import_message(types[0])
            except (ImportError, ValueError) as err:
                self._ignore(name, f'its type {types[0]} is not installed ({err})')
                continue
            offered = [qos_from_rclpy(info.qos_profile) for info in publishers]
            digest = publishers[0].topic_type_hash
            try:
                self.bag.add_topic(name, types[0], offered,
                                   type_description_hash=str(digest) if digest.version > 0
                                   else None)
            except BagWriteError as err:
                self._fail(err)
                return
            request = request_profile(offered, self.qos_depth)
            self._subs[name] = self.create_subscription(
                msg_type, name, partial(self._on_message, name), qos_to_rclpy(request),
                raw=True)
            self.get_logger().info(
                f'recording {name} [{types[0]}] from {len(publishers)} publisher(s), '
                f'{"reliable" if request.reliable else "best effort"}')

    def _ignore(self, name: str, reason: str) -> None:
        self._ignored.add(name)
        self.get_logger().warning(f'not recording {name}: {reason}')

    def _on_message(self, topic: str, data: bytes, info: dict) -> None:
        if self.failed:
            return
        log_time = info.get('received_timestamp') or time.time_ns()
        try:
            self.bag.write(topic, data, log_time=log_time,
                           publish_time=info.get('source_timestamp') or log_time,
                           sequence=info.get('publication_sequence_number') or 0)
        except BagWriteError as err:
            self._fail(err)
            return
        self.received += 1

    def _flush(self) -> None:
        if self.failed:
            return
        try:
            self.bag.maybe_flush()
        except BagWriteError as err:
            self._fail(err)

    def _fail(self, err: BagWriteError) -> None:
        if not self.failed:
            self.failed = str(err)
            self.get_logger().error(self.failed)

    # -- the sim node's configuration -------------------------------------------------------

    def _sim_instances(self) -> set[bytes]:
        """GIDs of the sim node's /parameter_events publishers: one per running instance."""
        namespace, _, name = self.sim_name.rpartition('/')
        return {bytes(info.endpoint_gid)
                for info in self.get_publishers_info_by_topic('/parameter_events')
                if info.node_name == name and info.node_namespace == (namespace or '/')}

    def _query_sim(self) -> None:
        now = time.monotonic()
        if self._sim_state == 'done':
            # A sim restarted under the same name (killed, relaunched with other parameters)
            # is a new participant: a GID we have not seen. Its parameters describe what is
            # recorded from now on, so they are read and stored again (last one wins).
            new = self._sim_instances() - self._sim_seen
            if not new:
                return
            self._sim_seen |= new
            self._sim_state, self._sim_since = 'waiting', now
            self.get_logger().info(f'a new instance of {self.sim_name} appeared (restarted?): '
                                   'reading its parameters again')
        if self._sim_state == 'querying' and now - self._sim_since > self.sim_timeout:
            self._sim_state = 'waiting'  # no answer: try again
        if self._sim_state == 'querying':
            return
        if not self._sim.services_are_ready():
            if self._sim_state == 'waiting' and now - self._sim_since > self.sim_timeout:
                self._sim_state = 'absent'
                reason = (f'no parameter services of {self.sim_name} within '
                          f'{self.sim_timeout:g} s of the start; recorded without the '
                          'simulator configuration')
                self._metadata(runinfo.SOURCE, runinfo.source_record(self.sim_name, False,
                                                                     reason))
                self.get_logger().warning(reason)
            return
        self._sim_state, self._sim_since = 'querying', now
        self._sim_seen |= self._sim_instances()
        self._sim.list_parameters(callback=self._on_parameter_names)

    def _on_parameter_names(self, future) -> None:
        try:
            names = list(future.result().result.names)
        except Exception as err:  # noqa: BLE001 - a failed service call is retried
            self.get_logger().warning(f'listing parameters of {self.sim_name} failed: {err}')
            self._sim_state = 'waiting'
            return
        self._sim.get_parameters(names, callback=partial(self._on_parameter_values, names))

    def _on_parameter_values(self, names: list[str], future) -> None:
        try:
            values = [parameter_value_to_python(v) for v in future.result().values]
        except Exception as err:  # noqa: BLE001
            self.get_logger().warning(f'reading parameters of {self.sim_name} failed: {err}')
            self._sim_state = 'waiting'
            return
        params = dict(zip(names, values, strict=True))
        self._metadata(runinfo.PARAMETERS, runinfo.parameters_record(params))
        self._metadata(runinfo.GEOMETRY, runinfo.geometry_record(params))
        self._metadata(runinfo.SOURCE, runinfo.source_record(self.sim_name, True))
        self._sim_state = 'done'
        self._sim_seen |= self._sim_instances()
        self.get_logger().info(f'stored {len(params)} parameters of {self.sim_name}')

    def _on_parameter_event(self, event: ParameterEvent) -> None:
        if event.node != self.sim_name or self._sim_state != 'done':
            return
        changed = {p.name: parameter_value_to_python(p.value)
                   for p in list(event.new_parameters) + list(event.changed_parameters)}
        if changed:
            stamp = event.stamp.sec * 1_000_000_000 + event.stamp.nanosec
            self._metadata(runinfo.PARAMETER_CHANGE, runinfo.change_record(changed, stamp))
            self.get_logger().info(f'stored parameter change of {self.sim_name}: '
                                   f'{", ".join(sorted(changed))}')

    def _metadata(self, name: str, data: dict[str, str]) -> None:
        if self.failed:
            return
        try:
            self.bag.add_metadata(name, data)
        except BagWriteError as err:
            self._fail(err)

    # -- shutdown ---------------------------------------------------------------------------

    def drain(self, executor, max_seconds: float = 2.0) -> None:
        """Spin until no more messages arrive (those already received by DDS are written)."""
        deadline = time.monotonic() + max_seconds
        while time.monotonic() < deadline and not self.failed:
            before = self.received
            for _ in range(5):
                executor.spin_once(timeout_sec=0.02)
            if self.received == before:
                return

    def close(self) -> None:
        """Close the bag and log what it holds."""
        try:
            info = self.bag.close()
        except BagWriteError as err:
            self._fail(err)
            return
        if self.bag.error:
            self.get_logger().error(f'bag {self.bag.path} left unfinished after a write error; '
                                    f'recover it with: python -m bearing_sim_ros.bag recover '
                                    f'{self.bag.path}')
            return
        files = len(info['relative_file_paths'])
        self.get_logger().info(
            f'closed {self.bag.path}: {info["message_count"]} messages on '
            f'{len(info["topics_with_message_count"])} topics in {files} file(s)')


def main(args=None) -> int:
    """Run the recorder until SIGINT/SIGTERM; exit status 1 if the bag could not be written."""
    exit_if_help(args, __doc__, 'recorder')
    error = init_rclpy(args)
    if error:
        print(error, file=sys.stderr)
        return 1
    stop = stop_on_signals()
    try:
        node = Recorder()
    except (BagWriteError, ValueError) as err:
        rclpy.logging.get_logger('recorder').error(str(err))
        rclpy.try_shutdown()
        return 1
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop.is_set() and not node.failed:
            executor.spin_once(timeout_sec=0.1)
        node.drain(executor)
    finally:
        node.close()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return 1 if node.failed else 0


if __name__ == '__main__':
    sys.exit(main())
