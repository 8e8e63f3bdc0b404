# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Render an HTML page in headless Chromium (Debian's ``chromium``) and say what is wrong with it.

Two runs of the browser on a file:// URL, no network: one writes a screenshot, one dumps the
DOM after the page's scripts ran (``--virtual-time-budget`` lets timers and promises settle).
Chromium prints every console message of the page on stderr as a ``CONSOLE`` line with
``--enable-logging=stderr --v=0`` (console.log, console.error and uncaught exceptions alike;
the level is not printed): the report writes nothing to the console when it renders, so any
such line counts as a problem.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
import re
import shutil
import subprocess

CHROMIUM = '/usr/bin/chromium'
FLAGS = ('--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--enable-logging=stderr', '--v=0', '--virtual-time-budget=10000')
WINDOW = '--window-size=1400,3000'
TIMEOUT_S = 180


def chromium_or_reason() -> tuple[str | None, str]:
    """Return (the chromium executable, '') or (None, why it is missing and cannot be had).

    When it is missing and apt-get is there and we are root, Debian's ``chromium`` package is
    installed (as ``make test`` does before the suite).
    """
    found = shutil.which('chromium') or (CHROMIUM if os.path.exists(CHROMIUM) else None)
    if found:
        return found, ''
    apt = shutil.which('apt-get')
    if apt is None or os.geteuid() != 0:
        return None, ('chromium is not installed and cannot be installed here (needs apt-get '
                      "and root: apt-get install chromium, Debian's package)")
    for cmd in ([apt, 'update', '-q'], [apt, 'install', '-y', '-q', 'chromium']):
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=900, check=False)
        if done.returncode != 0:
            return None, (f'chromium is not installed and {" ".join(cmd[1:3])} failed: '
                          f'{done.stderr.strip().splitlines()[-1:]}')
    found = shutil.which('chromium')
    return (found, '') if found else (None, 'apt-get install chromium gave no chromium')


@dataclass
class Rendered:
    """What the browser made of a page."""

    screenshot: str
    dom: str
    console: list[str]
    """The page's console messages (``CONSOLE`` lines of chromium's log)."""


def render(chromium: str, page: str, workdir: str) -> Rendered:
    """Screenshot and DOM dump of ``page`` (a file path) in headless chromium."""
    url = 'file://' + os.path.abspath(page)
    png = os.path.join(workdir, 'screenshot.png')
    console: list[str] = []
    outputs = []
    for k, action in enumerate((f'--screenshot={png}', '--dump-dom')):
        profile = os.path.join(workdir, f'profile{k}')
        done = subprocess.run([chromium, *FLAGS, f'--user-data-dir={profile}', WINDOW, action,
                               url], capture_output=True, text=True, timeout=TIMEOUT_S,
                              check=False)
        console += [line for line in done.stderr.splitlines() if ':CONSOLE' in line]
        outputs.append(done.stdout)
    return Rendered(png, outputs[1], sorted(set(console)))


def non_white_fraction(png: str) -> tuple[float, int]:
    """Fraction of pixels that are not (near) white, and the number of distinct colours."""
    # matplotlib's reader (Pillow underneath, a dependency of matplotlib: no key of its own).
    from matplotlib import image
    import numpy as np

    pixels = image.imread(png)
    rgb = pixels if pixels.dtype == np.uint8 else np.round(pixels * 255).astype(np.uint8)
    flat = rgb[..., :3].reshape(-1, 3)
    colours = len(np.unique(flat.astype(np.uint32) @ np.array([1 << 16, 1 << 8, 1],
                                                                dtype=np.uint32)))
    return float(np.mean(flat.min(axis=1) < 235)), colours


def problems(rendered: Rendered, figures: int) -> list[str]:
    """Everything wrong with a rendered report page that should hold ``figures`` plots.

    A missing or blank screenshot (under 3 % non-white pixels or under 50 colours), fewer
    plotly-drawn plots than figures (plotly draws each in an ``svg.main-svg``), the page's
    renderer not having finished (``data-rendered`` on ``<body>``), any console message.
    """
    out = []
    if not os.path.exists(rendered.screenshot):
        out.append('no screenshot was written')
    else:
        fraction, colours = non_white_fraction(rendered.screenshot)
        if fraction < 0.03 or colours < 50:
            out.append(f'blank screenshot: {fraction:.1%} non-white pixels, {colours} colours')
    plots = len(re.findall(r'<svg[^>]*class="main-svg"', rendered.dom))
    if plots < figures:
        out.append(f'{plots} svg.main-svg elements in the DOM for {figures} figures')
    if f'data-rendered="{figures}"' not in rendered.dom:
        out.append(f'the page did not report {figures} figures rendered (data-rendered)')
    out += [f'console: {line}' for line in rendered.console]
    return out
