"""Two measurements behind the reading of docs/optimize.md (SIMULATED).

    python scripts/optimize_notes.py

1. Estimate noise against bout length: random-search sessions on three virtual participants,
   the SD of (estimated - true change at the walked state) around each session's mean offset
   (the Power-Off baseline's error is common to a session and does not rank candidates).
2. How many evaluations Bayesian optimisation needs on the *fully adapted* landscape with a
   known noise (1.5 % SD), without the breath model: the median fraction of the achievable
   reduction over the 10-participant cohort after 10, 15 and 25 evaluations.
"""

from __future__ import annotations

import math

import numpy as np
from threadpoolctl import threadpool_limits


def bout_noise() -> None:
    from hipexo.optimize import make_optimizer
    from hipexo.optimize.bouts import BoutPolicy
    from hipexo.optimize.loop import LoopConfig, run_session
    from hipexo.optimize.space import Space
    from hipexo.optimize.virtual import VirtualSource
    from hipexo.twin.landscape import make_landscape_cohort

    for bout in (60.0, 90.0, 120.0):
        errs = []
        for i in range(3):
            p = make_landscape_cohort(10, 0)[i]
            space = Space.build(["onset", "peak", "end", "mag"])
            cfg = LoopConfig(budget_s=2400.0, policy=BoutPolicy(bout_s=bout), adaptation="none")
            rows, _ = run_session(space, make_optimizer("random", space, i), VirtualSource(p, i), cfg)
            e = np.array([r["estimated_change_pct"] - r["true_change_pct"] for r in rows[1:]])
            errs.append(e - e.mean())
        print(f"bout {bout:.0f} s: estimate error SD {np.concatenate(errs).std():.1f} % of Power-Off")


def evaluations_needed() -> None:
    from hipexo.optimize import make_optimizer
    from hipexo.optimize.delivery import load_map
    from hipexo.optimize.space import Space
    from hipexo.twin.landscape import make_landscape_cohort

    m = load_map()
    space = Space.build(["onset", "peak", "end", "mag"])
    for n in (10, 15, 25):
        fr = []
        for i, p in enumerate(make_landscape_cohort(10, 0)):
            rng = np.random.default_rng(i)
            opt = make_optimizer("bo", space, 0, drift=False, prior=False)  # as measured in the docs
            for _ in range(n):
                x = opt.ask()
                opt.tell(x, p.change_pct(m(space.profile(x)), math.inf) + rng.normal(0, 1.5), 1.5)
            best = p.change_pct(m(space.profile(opt.recommend())), math.inf)
            fr.append(best / p.achievable_change_pct())
        print(f"BO, {n} evaluations of the fully adapted landscape (SD 1.5 %): "
              f"median fraction {np.median(fr):.2f}")


if __name__ == "__main__":
    with threadpool_limits(1):
        bout_noise()
        evaluations_needed()
