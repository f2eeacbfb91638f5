"""Progress lines with an estimated time to completion, for runs that stop at a criterion or a step count.

A run that stops when its residuals fall below their tolerances (compression to static, the explicit
solver's Eq. (21)) has no known length. Its residuals, though, fall roughly exponentially once it
settles, so the time left is estimated from the recent slope of the slowest criterion's
``log(value / tolerance)`` against wall time (a least-squares line through the last ``window``
samples). While there is no clear downward trend (still loading, oscillating) the estimate is "?"; it is
an estimate and printed as one (``~``). A run of known length (a transient with ``n`` steps)
extrapolates the seconds per step.
"""
from __future__ import annotations

import math
import sys
import time
from collections import deque
from typing import Callable, Mapping

__all__ = ["ConvergenceEta", "format_seconds", "printer"]


def format_seconds(s: float | None) -> str:
    """``"?"``, ``"42 s"``, ``"3 min 5 s"`` or ``"2 h 07 min"``."""
    if s is None or not math.isfinite(s) or s < 0:
        return "?"
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


class ConvergenceEta:
    """Seconds left until every ``value <= tolerance``, from the trend of the slowest criterion.

    Args:
        tolerances: criterion name -> tolerance (> 0); criteria missing from a sample are ignored.
        window: samples in the fitted trend (>= 3).
        spacing: shortest wall time between kept samples (s): the trend spans about ``window * spacing``
            seconds, long enough to average over the residuals' wiggles.
        min_correlation: an estimate needs the samples' correlation of distance with time below
            ``-min_correlation`` (a clear downward trend).
    """

    def __init__(self, tolerances: Mapping[str, float], window: int = 12, spacing: float = 0.5,
                 min_correlation: float = 0.8) -> None:
        if window < 3:
            raise ValueError(f"window must be >= 3 samples, got {window}")
        self.tolerances = {k: float(v) for k, v in tolerances.items() if v is not None and float(v) > 0}
        self.spacing = float(spacing)
        self.min_correlation = float(min_correlation)
        self._hist: deque[tuple[float, float]] = deque(maxlen=window)

    def distance(self, values: Mapping[str, float]) -> float | None:
        """max over the criteria of log(value / tolerance): <= 0 once all are met; None if none is known."""
        d = [math.log(max(float(values[k]), 1e-300) / tol) for k, tol in self.tolerances.items()
             if k in values and values[k] is not None and math.isfinite(float(values[k]))]
        return max(d) if d else None

    def update(self, values: Mapping[str, float], now: float | None = None) -> float | None:
        """Add a sample at wall time ``now`` (s); returns the estimated seconds left, or None (unknown)."""
        now = time.monotonic() if now is None else now
        d = self.distance(values)
        if d is None:
            return None
        if d <= 0:
            self._hist.clear()
            return 0.0
        if not self._hist or now - self._hist[-1][0] >= self.spacing:
            self._hist.append((now, d))
        pts = list(self._hist) if self._hist[-1][0] == now else [*self._hist, (now, d)]
        if len(pts) < 3:
            return None
        ts = [t for t, _ in pts]
        ds = [v for _, v in pts]
        tm, dm = sum(ts) / len(ts), sum(ds) / len(ds)
        var = sum((t - tm) ** 2 for t in ts)
        if var <= 0:
            return None
        cov = sum((t - tm) * (v - dm) for t, v in zip(ts, ds))
        var_d = sum((v - dm) ** 2 for v in ds)
        slope = cov / var
        # no clear downward trend (loading, oscillating): no estimate rather than a wild one
        if not slope < 0 or var_d <= 0 or cov / math.sqrt(var * var_d) > -self.min_correlation:
            return None
        return d / -slope


def printer(label: str, describe: Callable[[int, Mapping], str], *, tolerances: Mapping[str, float] | None = None,
            total_steps: int | None = None, every_s: float = 5.0, stream=None):
    """A ``progress(step, info)`` callback writing ``label: <describe(step, info)>, ETA ~...`` to stderr.

    Redrawn in place on a terminal, one line every ``every_s`` seconds otherwise (logs of batch jobs).
    With ``total_steps`` the ETA extrapolates the time per step; with ``tolerances`` it follows
    :class:`ConvergenceEta` on ``info``; with neither no ETA is shown.
    """
    stream = sys.stderr if stream is None else stream
    tty = stream.isatty()
    head = "\r" if tty else ""
    last = [-1e9]
    start = [None]
    eta = ConvergenceEta(tolerances) if tolerances else None

    def show(step: int, info: Mapping) -> None:
        now = time.monotonic()
        if start[0] is None:
            start[0] = (now, step)
        left = eta.update(info, now) if eta is not None else None
        if total_steps is not None and step > start[0][1]:
            t0, s0 = start[0]
            left = (now - t0) / (step - s0) * max(total_steps - step, 0)
        if not tty and now - last[0] < every_s:
            return
        last[0] = now
        tail = f", ETA ~{format_seconds(left)}" if (eta is not None or total_steps is not None) else ""
        line = f"{head}{label}: {describe(step, info)}{tail}"
        print(line + ("\033[K" if tty else ""), end="" if tty else "\n", file=stream, flush=True)

    return show
