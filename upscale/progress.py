"""A dependency-free progress bar on stderr: RVEs done, failures, elapsed time and ETA."""
from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["ProgressBar", "format_duration"]


def format_duration(seconds: float) -> str:
    if seconds != seconds or seconds == float("inf"):
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressBar:
    """``sweep [#####-----] 12/40 RVEs, 1 failed, 0:42 elapsed, ETA 1:38``.

    On a terminal it redraws one line (at most every ``interval`` s); otherwise
    (logs, CI) it prints a line at most every ``log_interval`` s and at the end.
    The ETA uses the rate of this run only (skipped RVEs of a resumed sweep do
    not count as fast work).
    """

    def __init__(self, total: int, *, initial: int = 0, label: str = "sweep", stream: TextIO | None = None,
                 enabled: bool = True, interval: float = 0.25, log_interval: float = 15.0, width: int = 28) -> None:
        self.total = max(int(total), 0)
        self.initial = int(initial)
        self.done = int(initial)
        self.failed = 0
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval if self.tty else log_interval
        self.width = width
        self.t0 = time.monotonic()
        self._last = -1e30
        self._drawn = False
        self._closed = False
        self._last_line = ""

    def line(self) -> str:
        frac = self.done / self.total if self.total else 1.0
        filled = int(round(self.width * frac))
        elapsed = time.monotonic() - self.t0
        new = self.done - self.initial
        remaining = self.total - self.done - self.failed
        eta = elapsed / new * remaining if new > 0 else float("nan")
        if remaining <= 0:
            eta = 0.0
        fail = f", {self.failed} failed" if self.failed else ""
        return (f"{self.label} [{'#' * filled}{'-' * (self.width - filled)}] {self.done}/{self.total} RVEs{fail}, "
                f"{format_duration(elapsed)} elapsed, ETA {format_duration(eta)}")

    def update(self, done: int, failed: int | None = None, *, force: bool = False) -> None:
        self.done = int(done)
        if failed is not None:
            self.failed = int(failed)
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last < self.interval:
            return
        self._last = now
        self._last_line = self.line()
        if self.tty:
            self.stream.write("\r" + self.line() + "\x1b[K")
            self._drawn = True
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        if not self.enabled or self._closed:
            return
        self._closed = True
        if self.tty or self._last_line != self.line():
            self.update(self.done, force=True)
        if self.tty and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
