"""Baselines: the paper's grid of conditions and uniform random search.

`Grid` is the paper's protocol (§2.4): end timing at five levels from 21 to 49 % x magnitude
0.06 and 0.12 Nm/kg, onset and peak fixed, each condition walked once (4 min in the
benchmark), in an order shuffled by the seed (the paper randomised its blocks); the
incumbent is the condition with the lowest estimate, as a grid study would pick it. Grid
levels of parameters outside the search space are taken from the space's fixed values;
run it in `grid_space(space)`, which widens the bounds to hold every level (otherwise levels
outside the bounds are clipped onto them).

`RandomSearch` draws uniformly from the feasible set; the incumbent is the lowest estimate.
"""

from __future__ import annotations

import numpy as np

from hipexo.config import defaults as D
from hipexo.optimize.base import Optimizer
from hipexo.optimize.space import Space

_GRID_LEVELS = {"onset_pct": (D.ONSET_PCT,), "peak_pct": (D.PEAK_PCT,),
                "end_pct": D.END_TIMING_LEVELS_PCT, "magnitude_nm_per_kg": D.MAGNITUDE_LEVELS_NM_PER_KG}


def grid_space(space: Space) -> Space:
    """`space` with its bounds widened to hold the paper's grid (its end timings 21-49 % lie
    partly below the participant model's box): the grid is run as the paper ran it."""
    lo, hi = space.lo.copy(), space.hi.copy()
    for j, n in enumerate(space.names):
        vals = np.array(_GRID_LEVELS[n], dtype=float)
        if n != "magnitude_nm_per_kg":  # timings: the unwrapped value nearest the bounds
            vals = np.where(vals + 100.0 <= hi[j], vals + 100.0, vals)
        lo[j], hi[j] = min(lo[j], vals.min()), max(hi[j], vals.max())
    return Space(space.names, lo, hi, dict(space.fixed), space.min_span_pct)


def paper_grid(space: Space) -> list[np.ndarray]:
    """The paper's ten conditions as unit-cube points of `space` (duplicates removed)."""
    pts, seen = [], set()
    for mag in D.MAGNITUDE_LEVELS_NM_PER_KG:
        for end in D.END_TIMING_LEVELS_PCT:
            cond = {"onset_pct": D.ONSET_PCT, "peak_pct": D.PEAK_PCT, "end_pct": end,
                    "magnitude_nm_per_kg": mag}
            x = space.repair(space.to_unit(cond))
            key = tuple(np.round(x, 12))
            if key not in seen:
                seen.add(key)
                pts.append(x)
    return pts


class Grid(Optimizer):
    name = "grid"

    def __init__(self, space: Space, seed: int = 0) -> None:
        super().__init__(space, seed)
        pts = paper_grid(space)
        order = np.random.default_rng([self.seed, 5]).permutation(len(pts))
        self._points = [pts[i] for i in order]
        self._asked = 0

    def ask(self) -> np.ndarray:
        x = self._points[self._asked % len(self._points)]
        self._asked += 1
        return x

    @property
    def done(self) -> bool:
        return self._asked >= len(self._points)


class RandomSearch(Optimizer):
    name = "random"

    def __init__(self, space: Space, seed: int = 0) -> None:
        super().__init__(space, seed)
        self._asked = 0

    def ask(self) -> np.ndarray:
        rng = np.random.default_rng([self.seed, 3, self._asked])
        self._asked += 1
        return self.space.sample(rng, 1)[0]
