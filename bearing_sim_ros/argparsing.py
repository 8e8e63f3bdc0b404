# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""An ``argparse`` parser whose usage errors are one line, as every other error of ours.

argparse prints the whole usage block before the error; a user who typed one wrong option
needs the option and the reason, and where to look for the rest.
"""

from __future__ import annotations

import argparse
import sys


class OneLineParser(argparse.ArgumentParser):
    """``ArgumentParser`` that reports a usage error in one line and exits with status 2."""

    def error(self, message: str):
        """Print ``<prog>: error: <message> (<prog> --help)`` on stderr and exit 2."""
        sys.stderr.write(f'{self.prog}: error: {message} (see {self.prog} --help)\n')
        sys.exit(2)
