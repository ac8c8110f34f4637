"""Tiny benchmark harness: timing helpers and the result record."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass
class Result:
    """One benchmark line. `ratio` = value / reference (reference measured in the same run)."""

    name: str
    value: float
    unit: str
    reference: float | None = None
    reference_name: str = ""
    goal: str = ""
    passed: bool | None = None

    @property
    def ratio(self) -> float | None:
        if self.reference in (None, 0):
            return None
        return self.value / self.reference


def median_time_s(fn: Callable[[], object], repeat: int = 7, number: int = 1) -> float:
    """Median over `repeat` runs of the time of `number` calls of `fn`, per call, s."""
    fn()  # warm-up (JIT compilation, caches)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter_ns()
        for _ in range(number):
            fn()
        times.append((time.perf_counter_ns() - t0) / number / 1e9)
    return float(np.median(times))
