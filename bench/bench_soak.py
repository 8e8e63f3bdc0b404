# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Soak: bearing_sim -> envelope_analyzer -> recorder, three processes, for ``--minutes``.

Runs on a ROS domain of its own (localhost discovery). Every 10 s the RSS of each process is
sampled. At the end the sim is stopped first (so the recorder gets its last batch), then the
analyzer, then the recorder, and the bag is read back:

- dropped / duplicated samples: the stamp steps of vibration/accel over the whole bag (every
  step must be exactly one batch, 100 ms);
- stamp drift: (last stamp - first stamp) - (last receive time - first receive time);
- the published-samples identity: for every recorded sim stream status,
  samples_published - 12 kHz x (status stamp - stamp of sample 0), in samples (one batch is
  1200);
- the sim's overruns, max lag, lag p99, and the analyzer's input status (resets, batches,
  rejected) and final alarm levels, as recorded on /diagnostics.

    .venv/bin/python bench/bench_soak.py [--minutes 10] [--out DIR] [--defect outer]
"""

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))

from machine import describe  # noqa: E402
import numpy as np  # noqa: E402
import pipeline  # noqa: E402

NS = '/soak/pump1'




def _interrupt(signum, frame):
    raise KeyboardInterrupt


def main() -> None:
    # Started in the background by a non-interactive shell, SIGINT is ignored: make SIGINT and
    # SIGTERM both end the run through the clean-up below.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--minutes', type=float, default=10.0)
    parser.add_argument('--out', help='work directory (kept); default: a temporary one')
    parser.add_argument('--defect', default='outer')
    parser.add_argument('--analyze-only', action='store_true',
                        help='only read the bag and logs already in --out')
    args = parser.parse_args()
    if args.analyze_only:
        analyze(args.out, {})
        return
    domain = pipeline.claim_domain(70)
    work = args.out or tempfile.mkdtemp(prefix='bearing_sim_soak_')
    os.makedirs(work, exist_ok=True)
    bag = os.path.join(work, 'bag')
    if os.path.exists(bag):
        shutil.rmtree(bag)
    print(f'machine: {describe()}; ROS_DOMAIN_ID={domain}; work dir {work}', flush=True)

    logs = {}

    def start(name, argv):
        logs[name] = open(os.path.join(work, f'{name}.log'), 'wb')  # noqa: SIM115
        return subprocess.Popen(argv, stdout=logs[name], stderr=subprocess.STDOUT,
                                start_new_session=True)

    # Recorder and analyzer first, so that they are subscribed before the sim's first batch.
    procs = {'recorder': start('recorder', pipeline.recorder_args(NS, bag)),
             'analyzer': start('analyzer', pipeline.analyzer_args(NS))}
    time.sleep(3.0)
    procs['sim'] = start('sim', pipeline.sim_args(NS, f'defect.location:={args.defect}'))
    rss = {k: [] for k in procs}
    t_start = time.monotonic()
    end = t_start + args.minutes * 60.0
    next_sample = t_start + 10.0     # (at t = 0 the sim has not even exec'd its interpreter)
    try:
        while time.monotonic() < end:
            if time.monotonic() >= next_sample:
                for k, p in procs.items():
                    rss[k].append(pipeline.rss_mb(p.pid))
                next_sample += 10.0
            dead = [k for k, p in procs.items() if p.poll() is not None]
            if dead:
                print(f'process(es) died early: {dead}', flush=True)
                break
            time.sleep(0.5)
        wall = time.monotonic() - t_start
    finally:
        codes = {k: pipeline.stop(procs[k]) for k in ('sim', 'analyzer', 'recorder')}
        for fh in logs.values():
            fh.close()
    print(f'ran {wall:.0f} s wall; exit codes {codes}')

    analyze(work, rss)


def analyze(work: str, rss: dict) -> None:
    """Read the bag and the sim's log in ``work`` and print the soak's figures."""
    bag = os.path.join(work, 'bag')
    rep = pipeline.stream_report(bag, NS)
    print('bag: ' + rep.describe())
    print(f'shaft_speed messages {rep.speed_messages} (accel {rep.batches})')
    sim_log = open(os.path.join(work, 'sim.log'), errors='replace').read()
    final = [ln for ln in sim_log.splitlines() if 'stopped after' in ln]
    print(f'sim: {final[-1].strip() if final else "no final line"}')
    published = [int(ln.split('stopped after ')[1].split()[0]) for ln in sim_log.splitlines()
                 if 'stopped after' in ln]
    # Sample 0 is (published - bag samples) before the bag's first sample: the batches the sim
    # published before the recorder matched (the bag ends with the sim's last batch: the sim is
    # stopped first).
    missed = (published[-1] - rep.batches * pipeline.BATCH) if published else 0
    start_stamp = rep.first_stamp_ns - missed * 1_000_000_000 // pipeline.RATE
    print(f'bag starts {missed // pipeline.BATCH} batches after the first one the sim published '
          '(before the recorder matched)')
    if rep.sim_status:
        last = rep.sim_status[-1][1]
        err = rep.schedule_errors(start_stamp)
        print(f'sim stream status (last of {len(rep.sim_status)} recorded): samples_published '
              f'{last["samples_published"]}, overruns {last["overruns"]}, max_lag_ms '
              f'{last["max_lag_ms"]}, lag_p50_ms {last["lag_p50_ms"]}, lag_p99_ms '
              f'{last["lag_p99_ms"]}, samples_ahead {last["samples_ahead"]}')
        p99s = [float(v['lag_p99_ms']) for _, v in rep.sim_status]
        print(f'  lag p99 over the run (10 s windows): median {np.median(p99s):.1f} ms, '
              f'max {max(p99s):.1f} ms')
        print('  schedule identity samples_published - rate x (status stamp - stamp of sample 0): '
              f'min {err.min():+.0f}, median {np.median(err):+.0f}, max {err.max():+.0f} '
              f'samples (one batch = {pipeline.BATCH})')
        bag_samples = rep.batches * pipeline.BATCH
        print(f'  samples in the bag {bag_samples} vs published {last["samples_published"]} '
              'at the last recorded status')
    print(f'stamp drift vs wall clock (stamp span - receive-time span): {rep.drift_ms:+.1f} ms '
          f'over {(rep.last_log_ns - rep.first_log_ns) / 1e9:.0f} s')
    if rep.analyzer_status:
        _, v, msg = rep.analyzer_status[-1]
        resets = sorted({m for _, _, m in rep.analyzer_status if m.startswith('window reset')})
        print(f'analyzer input status (last of {len(rep.analyzer_status)}): batches '
              f'{v["batches"]}, rejected {v["rejected"]}, resets {v["resets"]}, windows '
              f'{v["windows"]}; reset messages: {resets or "none"}')
    levels = {k.split(': ', 1)[1]: {b'\x00': 'OK', b'\x01': 'WARN', b'\x02': 'ERROR',
                                    b'\x03': 'STALE'}.get(v, v)
              for k, v in rep.alarm_levels.items()}
    print(f'analyzer final mode levels: {levels}')
    if rss:
        with open(os.path.join(work, 'rss.csv'), 'w') as fh:
            fh.write('t_s,' + ','.join(rss) + '\n')
            for i in range(min(len(v) for v in rss.values())):
                fh.write(f'{10 * (i + 1)},' + ','.join(f'{rss[k][i]:.1f}' for k in rss) + '\n')
    for k, series in rss.items():
        a = np.array(series)
        if not len(a):
            continue
        per_min = ' '.join(f'{x:.1f}' for x in a[5::6])
        print(f'RSS {k}: first (10 s) {a[0]:.1f} MB, last {a[-1]:.1f} MB, max {np.nanmax(a):.1f}'
              f' MB ({len(a)} samples, every 10 s); each minute: {per_min}')
    print(f'load avg at the end: {", ".join(f"{x:.2f}" for x in os.getloadavg())}')
    ok = rep.contiguous and rep.batches > 0
    print('RESULT: zero dropped/duplicated samples' if ok else 'RESULT: samples lost or repeated')


if __name__ == '__main__':
    main()
