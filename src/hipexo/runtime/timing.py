"""Timing statistics of a periodic loop, from its per-tick records.

The loop (`hipexo.runtime.loop`) records, for every tick k, the monotonic start time
``start_ns[k]``, its lateness ``start_ns[k] - deadline_ns[k]`` and the compute time of the tick
body. From those this module derives the numbers a real-time controller is judged by:

* mean rate = (n - 1) / (start[n-1] - start[0]), Hz (ticks actually run, skipped ones count
  against it);
* period error = |start[k] - start[k-1] - T|; its 99th percentile and the longest period;
* overruns = ticks whose body ended after the next deadline (lateness + compute > T);
* drift = (start[n-1] - start[0]) - (n - 1 + skipped) T: on absolute deadlines it stays within
  one tick's lateness however long the run, a loop paced on relative sleeps accumulates it.

Example
-------
>>> import numpy as np
>>> start = np.arange(5) * 1_000_000          # perfect 1 kHz
>>> s = summarise(start, np.zeros(5), np.full(5, 20_000), period_s=0.001)
>>> round(s.mean_rate_hz, 6), s.period_p99_error_ms, s.overruns
(1000.0, 0.0, 0)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class TimingSummary:
    """Summary of a loop's timing. Periods in ms, compute times in us."""

    ticks: int
    duration_s: float
    period_s: float
    mean_rate_hz: float
    period_mean_ms: float
    period_p99_error_ms: float
    period_max_ms: float
    period_min_ms: float
    lateness_p99_ms: float
    lateness_max_ms: float
    compute_mean_us: float
    compute_p99_us: float
    compute_max_us: float
    overruns: int
    skipped: int
    drift_ms: float

    def as_dict(self) -> dict:
        """Plain dict (JSON-ready)."""
        return asdict(self)

    def one_line(self) -> str:
        """A short human summary, e.g. for a status bar."""
        return (
            f"{self.mean_rate_hz:.2f} Hz, p99 |dT| {self.period_p99_error_ms * 1e3:.0f} us, "
            f"max T {self.period_max_ms:.3f} ms, compute p99 {self.compute_p99_us:.0f} us, "
            f"overruns {self.overruns}"
        )


def period_error_ms(start_ns: np.ndarray, period_s: float) -> np.ndarray:
    """|start[k] - start[k-1] - T| per tick k >= 1, ms."""
    start = np.asarray(start_ns, dtype=np.int64)
    return np.abs(np.diff(start) - period_s * 1e9) / 1e6


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if len(x) else 0.0


def _max(x: np.ndarray) -> float:
    return float(np.max(x)) if len(x) else 0.0


def summarise(
    start_ns: np.ndarray,
    lateness_ns: np.ndarray,
    compute_ns: np.ndarray,
    *,
    period_s: float,
    overruns: int | None = None,
    skipped: int = 0,
) -> TimingSummary:
    """Timing summary of n consecutive ticks.

    Parameters
    ----------
    start_ns, lateness_ns, compute_ns : per-tick start time (monotonic ns), lateness behind
        the deadline (ns) and body compute time (ns), in tick order.
    period_s : the nominal period T, s.
    overruns : count over the whole run when the arrays hold only part of it; by default
        counted from the arrays (lateness + compute > T).
    skipped : deadlines the loop skipped to re-align after a long stall.
    """
    start = np.asarray(start_ns, dtype=np.int64)
    late = np.asarray(lateness_ns, dtype=np.float64)
    comp = np.asarray(compute_ns, dtype=np.float64)
    n = len(start)
    if not (len(late) == len(comp) == n):
        raise ValueError("start_ns, lateness_ns and compute_ns must have equal lengths")
    period_ns = period_s * 1e9
    if overruns is None:
        overruns = int(np.count_nonzero(late + comp > period_ns))
    span_ns = float(start[-1] - start[0]) if n > 1 else 0.0
    periods_ms = np.diff(start) / 1e6
    err_ms = np.abs(periods_ms - period_s * 1e3)
    return TimingSummary(
        ticks=n,
        duration_s=span_ns / 1e9,
        period_s=period_s,
        mean_rate_hz=(n - 1) / (span_ns / 1e9) if span_ns > 0 else 0.0,
        period_mean_ms=float(np.mean(periods_ms)) if n > 1 else 0.0,
        period_p99_error_ms=_pct(err_ms, 99),
        period_max_ms=_max(periods_ms),
        period_min_ms=float(np.min(periods_ms)) if n > 1 else 0.0,
        lateness_p99_ms=_pct(late, 99) / 1e6,
        lateness_max_ms=_max(late) / 1e6,
        compute_mean_us=float(np.mean(comp)) / 1e3 if n else 0.0,
        compute_p99_us=_pct(comp, 99) / 1e3,
        compute_max_us=_max(comp) / 1e3,
        overruns=int(overruns),
        skipped=int(skipped),
        drift_ms=(span_ns - (n - 1 + skipped) * period_ns) / 1e6 if n > 1 else 0.0,
    )
