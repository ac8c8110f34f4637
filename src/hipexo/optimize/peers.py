"""Peers: off-the-shelf optimisers run through the same sessions as hipexo's own.

* ``pycma`` — plain pycma with Zhang et al. 2017's settings (Science 356:1280): the default
  population 4 + floor(3 ln d) (eight conditions per generation for four parameters), initial
  step a quarter of each range, mean at the centre of the box, and the distribution mean as
  the optimum (their reported optimum is the mean of the last generation); no
  re-measurement. It is `hipexo.optimize.cmaes.CmaEs` with those options (the same
  pycma ask/tell and feasibility resampling), under its own name.
* ``tpe`` — optuna's tree-structured Parzen estimator with its defaults (`TPESampler(seed)`:
  ten random start-up trials, then TPE), ask-and-tell over the unit cube; a draw that breaks
  the ordering constraint is told to optuna as a failed trial (TPE ignores it) and drawn
  again, so only feasible profiles are walked; the recommendation is the lowest estimate
  (optuna's `best_trial`, `Optimizer.recommend`). Re-measurements are not told (TPE has no notion of them).
"""

from __future__ import annotations

import logging

import numpy as np

from hipexo.config import defaults as D
from hipexo.optimize.base import Optimizer
from hipexo.optimize.cmaes import CmaEs
from hipexo.optimize.space import Space

PEERS = ("pycma", "tpe")


class PycmaZhang(CmaEs):
    name = "pycma"

    def __init__(self, space: Space, seed: int = 0) -> None:
        super().__init__(space, seed, sigma0=D.OPTIMIZE_ZHANG_SIGMA0, incumbent="mean", start="centre", mirrors="none")


class OptunaTpe(Optimizer):
    name = "tpe"

    def __init__(self, space: Space, seed: int = 0) -> None:
        super().__init__(space, seed)
        import optuna  # only this peer needs it: the other optimisers never pay its import

        optuna.logging.set_verbosity(logging.WARNING)
        self.study = optuna.create_study(direction="minimize", sampler=optuna.samplers.TPESampler(seed=self.seed))
        self._dists = {f"x{j}": optuna.distributions.FloatDistribution(0.0, 1.0)
                       for j in range(space.dim)}
        self._failed = optuna.trial.TrialState.FAIL
        self._open: list[tuple[np.ndarray, optuna.trial.Trial]] = []

    def ask(self) -> np.ndarray:
        for _ in range(1000):
            trial = self.study.ask(self._dists)
            x = np.array([trial.params[f"x{j}"] for j in range(self.space.dim)])
            if self.space.feasible(x):
                self._open.append((x, trial))
                return x
            self.study.tell(trial, state=self._failed)
        x = self.space.repair(x)  # a box with a sliver of feasible profiles: repaired, told as drawn
        self._open.append((x, trial))
        return x

    def _told(self, x, y, se, t) -> None:
        for k, (xo, trial) in enumerate(self._open):
            if np.array_equal(xo, x):
                self.study.tell(trial, float(y))
                del self._open[k]
                return
