# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""bearing_sim node at 12 kHz real time: CPU use, batch-period jitter, instances per machine.

1. One node (outer-race defect) for ``--seconds`` (60): CPU use of its process (utime+stime
   over wall time), the receive-interval jitter of vibration/accel batches (|dt - 100 ms|,
   p50/p99/max) and the sample rate seen by a subscriber in another process.
2. N namespaced nodes side by side, N = 1, 2, ...: from each one's /diagnostics stream status
   over ``--fleet-seconds`` after a 10 s settle: overruns (a batch published more than one
   batch period late), lag p99 (last 10 s), and whether it kept up (no backlog: samples
   published = real-time schedule). Reported: the largest N whose every instance keeps up
   with lag p99 below one batch period. On a VM whose scheduler itself stalls now and then
   (see the host baseline), an occasional overrun is the host's; it is listed, not hidden.

Runs on its own ROS domain with localhost discovery.

    .venv/bin/python bench/bench_sim_node.py [--seconds 60] [--fleet-seconds 20] [--max-n 8]
"""

import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault('ROS_DOMAIN_ID', '88')
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

from machine import describe  # noqa: E402
import numpy as np  # noqa: E402
import pipeline  # noqa: E402

TICKS = os.sysconf('SC_CLK_TCK')
SETTLE_S = 10.0


def host_baseline(seconds: float = 30.0) -> str:
    """Lateness of a plain 10 Hz sleep loop: what the host's scheduler adds by itself."""
    late = []
    t0 = time.monotonic()
    for k in range(1, int(seconds * 10) + 1):
        delay = t0 + k * 0.1 - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        late.append(time.monotonic() - (t0 + k * 0.1))
    a = np.array(late) * 1e3
    return (f'host baseline, plain Python 10 Hz sleep loop over {seconds:.0f} s: wake-up '
            f'lateness p50 {np.percentile(a, 50):.2f} ms, p99 {np.percentile(a, 99):.2f} ms, '
            f'max {a.max():.2f} ms')


def cpu_seconds(pid: int) -> float:
    """Utime + stime of a process, s."""
    with open(f'/proc/{pid}/stat') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def start(ns: str, *params: str) -> subprocess.Popen:
    args = [sys.executable, '-m', 'bearing_sim_ros.nodes.bearing_sim', '--ros-args',
            '-r', f'__ns:={ns}']
    for p in params:
        args += ['-p', p]
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def single(node, executor, seconds: float) -> None:
    from sensor_msgs.msg import PointCloud2

    proc = start('/bench1', 'defect.location:=outer')
    recv = []
    node.create_subscription(PointCloud2, '/bench1/vibration/accel',
                             lambda m: recv.append(time.monotonic()), 100)
    deadline = time.monotonic() + 60
    while not recv and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    cpu0, wall0, n0 = cpu_seconds(proc.pid), time.monotonic(), len(recv)
    end = wall0 + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)
    cpu = (cpu_seconds(proc.pid) - cpu0) / (time.monotonic() - wall0)
    t = np.array(recv[n0:])
    dt = np.diff(t)
    jitter = np.abs(dt - 0.1) * 1e3
    rate = 1200 * (len(t) - 1) / (t[-1] - t[0])
    pipeline.stop(proc, timeout=10)
    print(f'single node, {seconds:.0f} s, outer race: CPU {cpu * 100:.1f} % of one core; '
          f'batch period {np.median(dt) * 1e3:.2f} ms median; '
          f'jitter p50 {np.percentile(jitter, 50):.2f} '
          f'ms, p99 {np.percentile(jitter, 99):.2f} ms, max {jitter.max():.2f} ms; '
          f'received {rate:.1f} samples/s')


def fleet(node, executor, seconds: float, max_n: int) -> None:
    from diagnostic_msgs.msg import DiagnosticArray

    best = 0
    for n in range(1, max_n + 1):
        stats = {}

        def on_diag(msg, stats=stats):
            for st in msg.status:
                if st.name.endswith(': stream'):
                    stats[st.name] = {kv.key: kv.value for kv in st.values}

        sub = node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 50)
        procs = [start(f'/fleet{n}_{i}', 'defect.location:=outer') for i in range(n)]
        cpu0 = {p.pid: None for p in procs}
        deadline = time.monotonic() + 60
        while len(stats) < n and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        settle = time.monotonic() + SETTLE_S       # start-up of the others (Numba load) over
        while time.monotonic() < settle:
            executor.spin_once(timeout_sec=0.1)
        base = {k: int(v['overruns']) for k, v in stats.items()}
        for p in procs:
            cpu0[p.pid] = cpu_seconds(p.pid)
        wall0 = time.monotonic()
        while time.monotonic() < wall0 + seconds:
            executor.spin_once(timeout_sec=0.05)
        wall = time.monotonic() - wall0
        cpu = sum(cpu_seconds(p.pid) - cpu0[p.pid] for p in procs) / wall
        overruns = sum(int(v['overruns']) - base.get(k, 0) for k, v in stats.items())
        lag = max(float(v['max_lag_ms']) for v in stats.values()) if stats else float('nan')
        p99 = max(float(v['lag_p99_ms']) for v in stats.values()) if stats else float('nan')
        behind = min(int(v['samples_ahead']) for v in stats.values()) if stats else -1
        for p in procs:
            pipeline.stop(p, timeout=10)
        node.destroy_subscription(sub)
        ok = len(stats) == n and behind >= -1200 and p99 < 100.0
        verdict = 'real time' if ok else 'NOT real time'
        print(f'{n} instance(s): lag p99 {p99:.1f} ms, max {lag:.1f} ms, {overruns} overruns in '
              f'{seconds:.0f} s, backlog {max(0, -behind)} samples, total CPU {cpu * 100:.0f} % '
              f'of one core -> {verdict}')
        if not ok:
            break
        best = n
    print(f'largest fleet that keeps real time (lag p99 < 1 batch, no backlog): {best}')


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=60.0)
    parser.add_argument('--fleet-seconds', type=float, default=20.0)
    parser.add_argument('--max-n', type=int, default=8)
    args = parser.parse_args()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    print(f'machine: {describe()}; ROS_DOMAIN_ID={os.environ["ROS_DOMAIN_ID"]}')
    rclpy.init()
    node = rclpy.create_node('bench_sim_node')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    print(host_baseline())
    try:
        single(node, executor, args.seconds)
        fleet(node, executor, args.fleet_seconds, args.max_n)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()   # Ctrl-C has already shut the context down


if __name__ == '__main__':
    main()
