"""CMA-ES through pycma's ask/tell, one candidate at a time.

Settings after Zhang et al. 2017 (CMA-ES over four ankle-assistance parameters): pycma's
default population 4 + floor(3 ln d) (8 for four parameters, Zhang's eight control laws per
generation); the initial step a fraction of each parameter's range (`OPTIMIZE_CMA_SIGMA0` in
the unit cube: 0.2, chosen by leave-one-family-out; Zhang's quarter is the pycma peer's); the
mean started at the space's anchor (the cube centre when feasible; `start="paper"`: the
paper's best profile). The box is pycma's own bound handling; a sample that breaks the
ordering constraint is replaced by a fresh sample of the same distribution (resampling keeps
the distribution's update unbiased), and after 50 failures repaired onto the feasible set.

Defaults chosen by leave-one-family-out (`scripts/optimize_lofo.py`, docs/optimize.md):
mirrored sampling of the whole generation (`OPTIMIZE_CMA_MIRRORS` "all": four pairs
m +- sigma y of eight, kept unconditionally; "pycma" is pycma's own count, about 0.16 lambda
after Brockhoff et al. 2010; "none" plain), so every direction is judged by two noisy
estimates; and the **distribution mean** as the incumbent (`OPTIMIZE_CMA_INCUMBENT` "mean",
Zhang's choice), a weighted recombination of the better half that averages the estimate
noise out. `incumbent="best"` recommends the evaluated candidate with the lowest estimate
instead (its estimate pooled by `Optimizer.estimates_now`). With ``pooling == "trend"`` each
generation is ranked after removing the session's own drift (`hipexo.optimize.trend`).

pycma draws from numpy's global generator: each instance keeps its own state and swaps it in
only around its own calls, so several instances (and anything else) never disturb each other.
"""

from __future__ import annotations

import contextlib
import io

import cma
import numpy as np

from hipexo.config import defaults as D
from hipexo.control.config import ProfileParams
from hipexo.optimize.base import Optimizer
from hipexo.optimize.prior import unit_prior
from hipexo.optimize.space import Space
from hipexo.optimize.trend import shrunk_slope

MIRRORS = ("none", "pycma", "all")  # no mirrored sampling, pycma's own count, every sample paired


class CmaEs(Optimizer):
    name = "cma"

    def __init__(self, space: Space, seed: int = 0, sigma0: float = D.OPTIMIZE_CMA_SIGMA0,
                 popsize: int | None = None, incumbent: str = D.OPTIMIZE_CMA_INCUMBENT,
                 start: str = D.OPTIMIZE_CMA_START, prior: dict | None = None,
                 mirrors: str = D.OPTIMIZE_CMA_MIRRORS, cma_options: dict | None = None) -> None:
        super().__init__(space, seed)
        if incumbent not in ("best", "mean"):
            raise ValueError(f"CMA-ES incumbent must be 'best' or 'mean', not {incumbent!r}")
        if start not in ("prior", "centre", "paper"):
            raise ValueError(f"CMA-ES start must be 'prior', 'centre' or 'paper', not {start!r}")
        if mirrors not in MIRRORS:
            raise ValueError(f"CMA-ES mirrors must be one of {', '.join(MIRRORS)}, not {mirrors!r}")
        start = "prior" if prior is not None else start
        self.incumbent = incumbent
        x0, stds = space.anchor(), None
        if start == "paper" and space.feasible(space.to_unit(ProfileParams())):
            # a published profile (clipped into the box), never a simulator's
            x0 = space.to_unit(ProfileParams())
        if start == "prior":  # the population's optimum, one between-person SD as the step

            mean, sd = unit_prior(space, prior)
            x0, stds = space.repair(mean), np.clip(sd, 0.02, 0.5) / sigma0
        self._rng_state = np.random.RandomState(self.seed + 1).get_state()
        opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,
                "verb_log": 0, "verb_disp": 0, "CMA_diagonal": False}
        if popsize is not None:
            opts["popsize"] = int(popsize)
        # mirrored sampling, every pair m +- sigma y kept (pycma's unconditional method): pycma
        # reads CMA_mirrors 1.0 as its own count (~0.16 lambda), a number > 1 as that many
        lam = int(popsize or 4 + int(3 * np.log(max(space.dim, 2))))
        n_mirr = {"none": 0.0, "pycma": 1.0, "all": float(lam // 2) if lam >= 4 else 1.0}[mirrors]
        opts.update({"CMA_mirrors": n_mirr, "CMA_mirrormethod": 0})
        opts.update(cma_options or {})  # any further pycma option (CMAOptions)
        if stds is not None:
            opts["CMA_stds"] = list(stds) + ([1.0] if space.dim == 1 else [])
        with self._own_rng(), contextlib.redirect_stdout(io.StringIO()):
            x0 = np.r_[x0, 0.5] if space.dim == 1 else x0
            self.es = cma.CMAEvolutionStrategy(x0, sigma0, opts)
        self._batch: list[np.ndarray] = []  # genotypes of the generation being handed out
        self._given = 0
        self._values: list[float] = []
        self._times: list[float] = []

    @contextlib.contextmanager
    def _own_rng(self):
        saved = np.random.get_state()
        np.random.set_state(self._rng_state)
        try:
            yield
        finally:
            self._rng_state = np.random.get_state()
            np.random.set_state(saved)

    def _x(self, z: np.ndarray) -> np.ndarray:
        return np.asarray(z[: self.space.dim], dtype=float)

    def _new_generation(self) -> None:
        with self._own_rng():
            batch = self.es.ask()
            for i, z in enumerate(batch):
                for _ in range(50):
                    if self.space.feasible(np.clip(self._x(z), 0, 1)):
                        break
                    z = self.es.ask(1)[0]
                batch[i] = z
        self._batch = [np.asarray(z, dtype=float) for z in batch]
        self._given = 0
        self._values = []
        self._times = []

    def ask(self) -> np.ndarray:
        if self._given >= len(self._batch):
            self._new_generation()
        z = self._batch[self._given]
        self._given += 1
        return self.space.repair(self._x(z))

    def _told(self, x, y, se, t) -> None:
        self._values.append(y)
        self._times.append(t)
        if len(self._values) == len(self._batch) and self._given == len(self._batch):
            values = np.array(self._values)
            if self.pooling == "trend":  # ranked at one time: the session's own drift removed

                beta = shrunk_slope([m for _, m in self.measurements().values()])
                values = values - beta * (np.array(self._times) - max(self._times))
            with self._own_rng():
                self.es.tell(self._batch, list(values))
            self._batch, self._given, self._values, self._times = [], 0, [], []

    def recommend(self) -> np.ndarray:
        if self.incumbent == "best":  # the lowest latest estimate among the evaluated points
            return super().recommend()
        mean = np.asarray(self.es.result.xfavorite, dtype=float)
        return self.space.repair(self._x(mean))
