"""Evaluation time: how long the participant walks each candidate.

* ``fixed``: every bout lasts `bout_s` (2 min as in Ding 2018 and Zhang 2017).
* ``adaptive``: after Martin & Collins' adaptive-sampling CMA-ES, time goes where it decides
  something. When the candidates measured recently are close compared with the measurement
  error (their spread is under two standard errors) they cannot be ranked, so the next bouts
  are longer (x 1.5, up to the longest); when they are far apart (spread over six SEs), short
  bouts rank them well enough, so the next bouts are shorter (/ 1.5, down to the shortest).
  The rule only looks at past estimates, so it is deterministic given them (resume-safe).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hipexo.config import defaults as D
from hipexo.errors import InputError

POLICIES = ("fixed", "adaptive")


@dataclass(frozen=True)
class BoutPolicy:
    kind: str = "fixed"
    bout_s: float = D.OPTIMIZE_BOUT_S
    min_s: float = D.OPTIMIZE_ADAPTIVE_BOUT_S[0]
    max_s: float = D.OPTIMIZE_ADAPTIVE_BOUT_S[1]
    window: int = 4  # estimates compared

    def __post_init__(self) -> None:
        if self.kind not in POLICIES:
            raise InputError(f"unknown bout policy {self.kind!r}; choose fixed or adaptive")
        if not (20.0 <= self.bout_s <= 1800.0):
            raise InputError(f"--bout-s must be 20-1800 s, got {self.bout_s:g}")
        if not (20.0 <= self.min_s <= self.max_s):
            raise InputError("adaptive bouts need 20 s <= shortest <= longest")

    def next_bout_s(self, estimates: Sequence[float], ses: Sequence[float], last_s: float | None) -> float:
        """Length of the next bout, s, from the estimates (and SEs) of the bouts so far."""
        if self.kind == "fixed":
            return self.bout_s
        start = float(np.clip(self.bout_s, self.min_s, self.max_s))
        if last_s is None or len(estimates) < self.window:
            return start if last_s is None else last_s
        y = np.asarray(estimates[-self.window :], dtype=float)
        se = float(np.median(np.asarray(ses[-self.window :], dtype=float)))
        spread = float(np.max(y) - np.min(y))
        if not (np.isfinite(spread) and np.isfinite(se)) or se <= 0:
            return last_s
        if spread < 2.0 * se:
            return float(min(self.max_s, last_s * 1.5))
        if spread > 6.0 * se:
            return float(max(self.min_s, last_s / 1.5))
        return last_s
