"""The one small interface every optimiser has (ask/tell in the unit cube, minimisation).

    opt = make_optimizer("bo", space, seed=3)
    x = opt.ask()                       # a feasible unit-cube point (Space.feasible)
    opt.tell(x, y, se, t=walked_frac)   # y: estimated change vs Power-Off, % (lower is better)
    best = opt.recommend()              # the incumbent: what it would give the wearer now

`t` is the time the observation was made (walking time / budget, 0-1): optimisers that model
the participant's adaptation use it, the others ignore it. Every optimiser is deterministic
given its seed and the sequence of (ask, tell), so replaying a stored session through a new
instance restores it exactly (`hipexo.optimize.store`). `learns_from_remeasure` says whether
re-measurements of the incumbent are told to it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from hipexo.optimize.space import Space


class Optimizer(ABC):
    name: str = ""
    learns_from_remeasure: bool = False

    def __init__(self, space: Space, seed: int = 0) -> None:
        self.space = space
        self.seed = int(seed)
        self.X: list[np.ndarray] = []
        self.y: list[float] = []
        self.se: list[float] = []
        self.t: list[float] = []
        self._noted: list[tuple[np.ndarray, float]] = []  # re-measurements not told (see note)

    @abstractmethod
    def ask(self) -> np.ndarray:
        """The next candidate (feasible, in the unit cube)."""

    def tell(self, x, y: float, se: float, t: float = 0.0) -> None:
        self.X.append(np.asarray(x, dtype=float).copy())
        self.y.append(float(y))
        self.se.append(float(se))
        self.t.append(float(t))
        self._told(self.X[-1], float(y), float(se), float(t))

    def _told(self, x: np.ndarray, y: float, se: float, t: float) -> None:  # noqa: B027
        """Hook for optimisers with internal state to update."""

    def note(self, x, y: float) -> None:
        """A re-measurement of `x` that is not told (its search state ignores it) but that
        replaces the point's estimate for `recommend`: the wearer's latest cost of it."""
        self._noted.append((np.asarray(x, dtype=float).copy(), float(y)))

    def recommend(self) -> np.ndarray:
        """Default incumbent: the candidate with the lowest estimate (its latest one)."""
        if not self.y:
            return self.space.anchor()
        latest: dict[bytes, tuple[float, np.ndarray]] = {}
        for x, y in zip(self.X, self.y, strict=True):
            latest[x.tobytes()] = (y, x)
        for x, y in self._noted:  # in the loop's order: each follows the candidates before it
            if x.tobytes() in latest:
                latest[x.tobytes()] = (y, x)
        return min(latest.values(), key=lambda v: v[0])[1]

    @property
    def done(self) -> bool:
        """True when the optimiser has nothing more to propose (the grid's end)."""
        return False
