"""Shared pieces of the command-line layer."""

from __future__ import annotations

import sys
import time

__all__ = ["EXIT_BAD_INPUT", "Progress"]

EXIT_BAD_INPUT = 2


class Progress:
    """Stage-by-stage progress on stderr (silent with ``--quiet``)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def __call__(self, message: str) -> None:
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:6.2f}s] {message}", file=sys.stderr, flush=True)
