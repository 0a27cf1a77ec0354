"""The progress display of long runs: a one-line bar on stderr, or the caller's callback."""

from __future__ import annotations

import sys
import time
from typing import Callable, Optional, Union

Progress = Union[None, bool, Callable[..., None]]


class _Bar:
    def __init__(self, what: str):
        self.what = what
        self.shown = False

    def __call__(self, done: int, total: int, elapsed: Optional[float] = None) -> None:
        width = 30
        frac = min(1.0, done / total) if total else 0.0
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        tail = f" {elapsed:.1f} s" if elapsed is not None else ""
        sys.stderr.write(f"\r{self.what} [{bar}] {done}/{total}{tail}  ")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def make(progress: Progress, what: str):
    """(callback or None, close function)."""
    if progress is True:
        if not sys.stderr.isatty():
            return None, lambda: None
        bar = _Bar(what)
        return bar, bar.close
    if progress is None or progress is False:
        return None, lambda: None
    if not callable(progress):
        raise TypeError("progress: expected True, False or a callable(done, total, ...)")
    return progress, lambda: None


def now() -> float:
    return time.perf_counter()
