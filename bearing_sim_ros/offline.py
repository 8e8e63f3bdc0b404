# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Offline work of ``bearing-sim`` (no rclpy): simulate into a bag, analyse a bag.

:func:`simulate_bag` steps the model as fast as it runs and writes the topics, message layout
and metadata records of a live recording (:mod:`bearing_sim_ros.bag.simstream` builds the
batches for the node and for this). :func:`analyze_bag` runs the envelope analyzer's
:class:`~bearing_sim_ros.dsp.streaming.StreamingAnalyzer` over a bag's accel stream.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
import math
import os
import shutil
import time
from typing import Any

import numpy as np

from .bag import runinfo
from .bag.meta import ros_distro
from .bag.simstream import TOPIC_TYPES, CdrEncoder, next_batch

SIM_NODE = '/bearing_sim'
STREAM_QOS_DEPTH = 100
"""The node's STREAM_QOS: reliable, keep-last 100, volatile."""


class OfflineError(Exception):
    """A bad input of an offline command (one line for the user)."""


BYTES_PER_SAMPLE = 8
"""Two float32 channels: what a bag holds per sample before compression (the side topics add
about 1 kB per batch)."""

MAX_STAMP_NS = 2**31 * 10**9
"""A ROS stamp's seconds are an int32: no sample may be stamped at or after 2038-01-19."""


def simulate_bag(values: Mapping[str, Any], duration: float, out: str,
                 progress: Callable[[float], None] | None = None,
                 start_ns: int | None = None,
                 should_stop: Callable[[], bool] | None = None) -> dict:
    """Simulate ``duration`` seconds with parameters ``values`` into the bag ``out``.

    ``should_stop`` is asked after every batch (a signal handler's flag): when it says yes, the
    bag is closed cleanly with what was simulated so far and the summary says
    ``interrupted``. Refused before anything is written: a duration that is not finite and
    positive, whose stamps would pass 2038 (int32 seconds), or whose bag (uncompressed) would
    not fit the free space of the disk.

    Returns a summary: samples, batches, wall seconds, simulated seconds per wall second,
    interrupted.

    Raises
    ------
    OfflineError
        For a duration or output that cannot be honoured, and if the model diverges (the bag
        then holds the batches before it, closed cleanly).
    """
    from .bag.qos import QosProfile
    from .bag.writer import BagWriter
    from .model import BearingSimulator
    from .model.simulator import ModelDivergedError

    if not (math.isfinite(duration) and duration > 0):
        raise OfflineError(f'--duration {duration:g}: must be > 0 s')
    if os.path.exists(out):
        raise OfflineError(f'--out {out}: already exists (choose a new bag directory)')
    sim = BearingSimulator(values)
    params = dict(sim.params)
    batch_size = int(params['batch_size'])
    start = time.time_ns() if start_ns is None else start_ns
    if start + duration * 1e9 >= MAX_STAMP_NS:
        raise OfflineError(f'--duration {duration:g}: the stamps would pass 2038-01-19, the end '
                           "of a ROS stamp's int32 seconds")
    need = duration * sim.sample_rate * BYTES_PER_SAMPLE
    parent = os.path.dirname(os.path.abspath(out))
    free = shutil.disk_usage(parent).free
    if need > free:
        raise OfflineError(f'--duration {duration:g}: the bag would take up to {need / 1e9:.3g} '
                           f'GB and {parent} has {free / 1e9:.3g} GB free')
    batches = max(1, math.ceil(duration * sim.sample_rate / batch_size))
    encoder = CdrEncoder(params['frame_id'], hardware_id=params['hardware_id'] or '/')
    topics = {rel: '/' + rel for rel in TOPIC_TYPES}
    offered = [QosProfile(history=1, depth=STREAM_QOS_DEPTH, reliability=1, durability=2)]
    wall0 = time.perf_counter()
    with BagWriter(out, custom_data={'bearing_sim_ros.source': 'simulate'}) as bag:
        for rel, type_name in TOPIC_TYPES.items():
            bag.add_topic(topics[rel], type_name, offered)
        bag.add_metadata(runinfo.RUN, runinfo.run_record(
            'simulate', recorder='bearing-sim simulate', namespace='/',
            topics=sorted(topics.values()), ros_distro=ros_distro(),
            rmw_implementation='none (written in-process, no DDS)',
            ros_domain_id=os.environ.get('ROS_DOMAIN_ID', '0')))
        bag.add_metadata(runinfo.PARAMETERS, runinfo.parameters_record(params))
        bag.add_metadata(runinfo.GEOMETRY, runinfo.geometry_record(params))
        bag.add_metadata(runinfo.SOURCE, runinfo.source_record(
            SIM_NODE, True, 'simulated in-process by bearing-sim simulate (no DDS)'))
        written, interrupted, diverged = 0, False, None
        for k in range(batches):
            try:
                batch = next_batch(sim, batch_size, start)
            except ModelDivergedError as err:
                diverged = err
                break
            for rel, data in encoder.encode(batch).items():
                bag.write(topics[rel], data, log_time=batch.stamp_ns,
                          publish_time=batch.stamp_ns, sequence=k + 1)
            written = k + 1
            if progress is not None:
                progress(written / batches)
            if should_stop is not None and should_stop():
                interrupted = written < batches
                break
        bag.close()
    seconds = written * batch_size / sim.sample_rate
    if diverged is not None:
        raise OfflineError(f'{diverged}; {out} holds the {seconds:g} s before it')
    wall = time.perf_counter() - wall0
    return {'samples': written * batch_size, 'batches': written, 'seconds': seconds,
            'wall_s': wall, 'realtime_factor': seconds / wall if wall > 0 else math.inf,
            'interrupted': interrupted}


@dataclass
class BagAnalysis:
    """Result of :func:`analyze_bag`."""

    path: str
    sample_rate: float
    shaft_hz: float | None
    geometry: Any
    windows: list = field(default_factory=list)
    levels: dict = field(default_factory=dict)
    last_trusted: Any = None
    batches: list = field(default_factory=list)
    start_ns: int = 0
    events: list = field(default_factory=list)
    namespace: str = '/'
    speed_source: str = 'none'
    notes: list = field(default_factory=list)

    def samples(self, start_ns: int | None = None, end_ns: int | None = None) -> np.ndarray:
        """Analysed channel of the batches stamped in [start_ns, end_ns) (all by default)."""
        parts = [x for st, x in self.batches if (start_ns is None or st >= start_ns)
                 and (end_ns is None or st < end_ns)]
        return np.concatenate(parts) if parts else np.zeros(0)

    def verdict(self) -> str:
        """Outer/inner/ball/cage (highest final alarm), healthy, or unknown."""
        if not self.windows or self.last_trusted is None:
            return 'unknown'
        raised = [m for m, lv in self.levels.items() if lv > 0]
        if not raised:
            return 'healthy'
        dets = self.last_trusted.detections

        def key(m):
            snr = dets[m].snr_db if m in dets else -math.inf
            return (self.levels[m], snr if math.isfinite(snr) else -math.inf)
        return max(raised, key=key)

    def to_json(self) -> dict:
        """Return the documented JSON object of ``bearing-sim analyze --json``."""
        from .dsp.detection import LEVEL_NAMES
        from .dsp.frequencies import MODES, fault_lines

        def num(v):
            return None if v is None or not math.isfinite(v) else round(float(v), 3)

        dets = self.last_trusted.detections if self.last_trusted is not None else {}
        lines = fault_lines(self.geometry, self.shaft_hz) if self.shaft_hz else {}
        modes = {}
        for m in MODES:
            det = dets.get(m)
            expected = det.expected_hz if det else (lines[m].fundamental_hz if m in lines
                                                   else None)
            modes[m] = {'level': LEVEL_NAMES[self.levels.get(m, 0)],
                        'expected_hz': num(expected),
                        'peak_hz': num(det.peak_hz) if det else None,
                        'snr_db': num(det.snr_db) if det else None}
        problems = sorted({w.input_problem for w in self.windows if w.input_problem})
        return {'namespace': self.namespace, 'verdict': self.verdict(), 'modes': modes,
                'shaft_hz': num(self.shaft_hz), 'speed_source': self.speed_source,
                'windows': len(self.windows), 'input_problems': problems,
                'notes': list(self.notes)}


ACCEL = 'vibration/accel'
SPEED = 'vibration/shaft_speed'


def stream_namespaces(topics) -> list[str]:
    """Namespaces of the ``vibration/accel`` topics among ``topics``, sorted (``/`` for root)."""
    out = set()
    for name in topics:
        if name == '/' + ACCEL or name.endswith('/' + ACCEL):
            out.add(name[:-len(ACCEL)].rstrip('/') or '/')
    return sorted(out)


def _in(namespace: str, relative: str) -> str:
    return ('' if namespace == '/' else namespace) + '/' + relative


def analyze_bag(path: str, progress: Callable[[float], None] | None = None,
                namespace: str | None = None) -> BagAnalysis:
    """Analyse the bag's one ``vibration/accel`` stream (or the one in ``namespace``).

    See :func:`analyze_bag_streams`; a bag with several streams needs ``namespace``.
    """
    wanted = None if namespace is None else [namespace]
    results = analyze_bag_streams(path, progress, wanted)
    if len(results) > 1:
        raise OfflineError(f'{path}: holds {len(results)} streams ('
                           f'{", ".join(r.namespace for r in results)}); choose a namespace')
    return results[0]


def analyze_bag_streams(path: str, progress: Callable[[float], None] | None = None,
                        namespaces: list[str] | None = None) -> list[BagAnalysis]:
    """Run the envelope analyzer over every ``vibration/accel`` stream of the bag.

    Each stream is paired with the topics of its own namespace only: ``/b/vibration/accel``
    with ``/b/vibration/shaft_speed`` (latest message at or before each batch), never with
    another namespace's speed. Without a speed topic in its namespace, the speed recorded in
    the bag's metadata for that namespace is used (``shaft_speed_rpm`` of the parameters record
    of a simulated or recorded run, ``rpm`` of an imported CWRU record), and the result says
    so; a stream with neither is refused. Sample rate from the metadata or from the batch
    stamps, bearing geometry from the metadata when present.

    Raises
    ------
    OfflineError
        One line: unreadable or damaged bag, no stream, a stream without any speed, metadata
        records that disagree.
    """
    from rosbags.typesys import Stores, get_typestore

    from .bag.errors import BagError
    from .bag.layout import LayoutError, decode_points, stamp_ns
    from .bag.reader import BagReader
    from .dsp.frequencies import BEARING_KEYS, geometry_from_params

    if not os.path.exists(path):
        raise OfflineError(f'{path}: no such file or directory')
    try:
        reader = BagReader(path)
    except (BagError, ValueError, OSError) as err:
        raise OfflineError(f'{path}: not a readable bag: {err}') from None
    found = stream_namespaces(reader.topics)
    if not found:
        raise OfflineError(f'{path}: the bag has no vibration/accel topic '
                           f'(topics: {", ".join(sorted(reader.topics)) or "none"})')
    if namespaces is not None:
        missing = [ns for ns in namespaces if ns not in found]
        if missing:
            raise OfflineError(f'{path}: no vibration/accel in {", ".join(missing)} (streams: '
                               f'{", ".join(found)})')
        found = list(namespaces)
    meta, meta_ns = _metadata(reader, path)
    bearing = {k: meta[k] for k in BEARING_KEYS if k in meta}
    streams = {}
    for ns in found:
        accel, speed = _in(ns, ACCEL), _in(ns, SPEED)
        stream = _Stream(BagAnalysis(path=path, sample_rate=float(meta.get('sample_rate') or 0),
                                     shaft_hz=None, geometry=geometry_from_params(bearing),
                                     namespace=ns), accel, bearing)
        own_meta = meta_ns is None or meta_ns == ns or len(found) == 1
        if speed in reader.topics:
            stream.result.speed_source = speed
        else:
            rpm = _recorded_rpm(meta) if own_meta else None
            if rpm is None:
                raise OfflineError(f'{path}: stream {accel} has no {speed} and the bag records '
                                   'no shaft speed for it; not analysed (no fault line is '
                                   'known without a speed)')
            stream.fixed_shaft_hz = rpm / 60.0
            stream.result.speed_source = f'metadata ({rpm:g} rpm)'
            stream.result.notes.append(
                f'no {speed} in the bag: the recorded {rpm:g} rpm is used for the whole stream')
        if not own_meta:
            stream.result.notes.append(
                f"the bag's geometry and parameter records describe the bearing in {meta_ns}; "
                f'used for {ns} too')
        streams[accel] = stream
    speeds = {_in(ns, SPEED): streams[_in(ns, ACCEL)] for ns in found
              if _in(ns, SPEED) in reader.topics}
    store = get_typestore(Stores.ROS2_JAZZY)
    total = max(1, sum(reader.topics[a].message_count for a in streams))
    done = 0
    topic = None
    try:
        for msg in reader.messages([*streams, *speeds]):
            topic = msg.topic
            if topic in speeds:
                rad_s = float(store.deserialize_cdr(msg.data, msg.type).data)
                speeds[topic].shaft_hz = rad_s / (2 * math.pi) if rad_s > 0 else None
                continue
            cloud = store.deserialize_cdr(msg.data, msg.type)
            streams[topic].push(decode_points(cloud), stamp_ns(cloud.header.stamp))
            done += 1
            if progress is not None:
                progress(done / total)
    except BagError as err:
        raise OfflineError(str(err)) from None
    except (LayoutError, ValueError, KeyError, AttributeError) as err:
        raise OfflineError(f'{path}: cannot decode {topic}: {err}') from None
    return [stream.finish() for stream in streams.values()]


def _metadata(reader, path: str) -> tuple[dict, str | None]:
    """Return the bag's parameters + geometry (+ CWRU) records merged, and their namespace.

    MCAP metadata records carry no CRC: a damaged byte there would silently move every fault
    line (a pitch diameter of 0.03104 instead of 0.03904 puts 2 x BSF on BPFO). Our records
    carry a digest (bag/seal.py) and the reader refuses a record that does not match it; for
    bags without digests, a recording holds both records, written from the same read-only
    values, so they must agree.
    """
    from .bag.errors import BagError

    try:
        params = runinfo.decoded(reader.metadata_record(runinfo.PARAMETERS))
        geometry = runinfo.decoded(reader.metadata_record(runinfo.GEOMETRY))
        cwru = runinfo.decoded(reader.metadata_record(runinfo.CWRU))
        run = runinfo.decoded(reader.metadata_record(runinfo.RUN))
    except BagError as err:
        raise OfflineError(f'{err} Not analysed: the fault frequencies depend on it.') from None
    for key in sorted(set(params) & set(geometry)):
        if params[key] != geometry[key]:
            raise OfflineError(f'{path}: the metadata records {runinfo.PARAMETERS} and '
                               f'{runinfo.GEOMETRY} disagree on {key} ({params[key]!r} vs '
                               f'{geometry[key]!r}): the bag is damaged; not analysed')
    namespace = run.get('namespace') if run else None
    return {**{f'cwru.{k}': v for k, v in cwru.items()}, **params, **geometry}, namespace


def _recorded_rpm(meta: Mapping[str, Any]) -> float | None:
    """Return the shaft speed the metadata records (parameters or CWRU record), rpm, or None."""
    for key in ('shaft_speed_rpm', 'cwru.rpm'):
        try:
            rpm = float(meta[key])
        except (KeyError, TypeError, ValueError):
            continue
        if math.isfinite(rpm) and rpm > 0:
            return rpm
    return None


class _Stream:
    """One namespace's accel stream through its own :class:`StreamingAnalyzer`."""

    def __init__(self, result: BagAnalysis, topic: str, bearing: Mapping[str, Any]):
        self.result, self.topic, self.bearing = result, topic, bearing
        self.shaft_hz: float | None = None          # latest vibration/shaft_speed
        self.fixed_shaft_hz: float | None = None    # from the metadata, when no speed topic
        self.analyzer = None
        self.config = None
        self.pending: list = []                     # batches until the stamps give the rate

    def push(self, points: np.ndarray, stamp: int) -> None:
        result = self.result
        shaft = self.fixed_shaft_hz if self.fixed_shaft_hz is not None else self.shaft_hz
        if not result.sample_rate:
            self.pending.append((points, stamp, shaft))
            if len(self.pending) < 2:
                return
            dt = self.pending[1][1] - self.pending[0][1]
            if dt <= 0:
                raise OfflineError(f'{result.path}: {self.topic} stamps do not increase; no '
                                   'sample rate in the metadata either')
            result.sample_rate = float(int(round(len(self.pending[0][0]) * 1e9 / dt)))
        if self.analyzer is None:
            from .dsp.config import AnalyzerConfig
            from .dsp.streaming import StreamingAnalyzer
            from .model.params import ParameterError
            try:
                self.config = AnalyzerConfig.from_params(
                    {**self.bearing, 'sample_rate': int(result.sample_rate)})
            except ParameterError as err:
                raise OfflineError(f'{result.path}: metadata: {err}') from None
            self.analyzer = StreamingAnalyzer(self.config)
            result.start_ns = self.pending[0][1] if self.pending else stamp
        batches, self.pending = self.pending or [(points, stamp, shaft)], []
        for pts, st, sh in batches:
            out = self.analyzer.push(pts, st, result.sample_rate, sh)
            result.batches.append((st, pts[:, 1 if self.config.channel == 'y' else 0]))
            result.events.extend(out.events)
            for w in out.windows:
                result.windows.append(w)
                if w.trusted:
                    result.last_trusted = w
                    result.shaft_hz = w.shaft_hz

    def finish(self) -> BagAnalysis:
        result = self.result
        if self.analyzer is not None:
            result.levels = self.analyzer.levels
        last = self.fixed_shaft_hz if self.fixed_shaft_hz is not None else self.shaft_hz
        if result.shaft_hz is None and last is not None:
            result.shaft_hz = last
        return result
