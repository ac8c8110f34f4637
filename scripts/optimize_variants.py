"""Optimiser settings measured on the issue's benchmark cohort (SIMULATED), for docs/optimize.md.

    python scripts/optimize_variants.py                 # every variant below (~10 min, 2 cores)
    python scripts/optimize_variants.py "cma best"      # one variant by its label

Each variant runs 10 landscape participants x 3 seeds x 30 walking minutes (2-min bouts,
re-measurement of the incumbent every 4 candidates unless said) and prints the median
fraction of the achievable reduction reached by the final incumbent (TRUE, fully adapted,
as in the benchmark), the median of the best fraction among the evaluated profiles (what a
perfect pick from the same bouts would reach), and the share of runs beating the paper's
best grid condition. The optimiser never sees the true values.
"""

from __future__ import annotations

import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

VARIANTS = {
    "bo": ("bo", {}, {}),
    "bo lowest latest estimate": ("bo", {"recommend_from": "observed"}, {}),
    "bo posterior minimum": ("bo", {"recommend_from": "posterior"}, {}),
    "bo posterior minimum, 90-s bouts": ("bo", {"recommend_from": "posterior"}, {"bout": 90.0}),
    "bo length scale >= 0.2": ("bo", {"length_scale_min": 0.2}, {}),
    "bo length scale >= 0.2, 8 Sobol": ("bo", {"length_scale_min": 0.2, "n_initial": 8}, {}),
    "bo 10 Sobol": ("bo", {"n_initial": 10}, {}),
    "bo re-measure every 6": ("bo", {}, {"every": 6}),
    "bo no time input": ("bo", {"drift": False}, {}),
    "cma mean": ("cma", {"incumbent": "mean"}, {}),
    "cma best": ("cma", {"incumbent": "best"}, {}),
    "cma best, re-measure every 8": ("cma", {"incumbent": "best"}, {"every": 8}),
    "cma best, no re-measurement": ("cma", {"incumbent": "best"}, {"every": 10_000}),
    "cma best, step 0.35": ("cma", {"incumbent": "best", "sigma0": 0.35}, {}),
    "cma best, population 6": ("cma", {"incumbent": "best", "popsize": 6}, {}),
    "cma mean, population 4, step 0.3": ("cma", {"incumbent": "mean", "popsize": 4, "sigma0": 0.3}, {}),
    "random": ("random", {}, {}),
}


def one(args) -> tuple[float, float, bool]:
    i, seed, name, options, loop = args
    from threadpoolctl import threadpool_limits

    from hipexo.optimize import make_optimizer
    from hipexo.optimize.bouts import BoutPolicy
    from hipexo.optimize.loop import LoopConfig, run_session
    from hipexo.optimize.space import Space
    from hipexo.optimize.virtual import VirtualSource
    from hipexo.twin.landscape import make_landscape_cohort

    with threadpool_limits(1):
        p = make_landscape_cohort(10, 0)[i]
        space = Space.build(["onset", "peak", "end", "mag"])
        cfg = LoopConfig(budget_s=1800.0, policy=BoutPolicy("fixed", loop.get("bout", 120.0)),
                         remeasure_every=loop.get("every", 4))
        rows, _ = run_session(space, make_optimizer(name, space, seed, **options),
                              VirtualSource(p, seed), cfg)
        achievable = p.achievable_change_pct()
        final = rows[-1]["incumbent_true_change_adapted_pct"]
        best = min(r["true_change_adapted_pct"] for r in rows[1:])
        return final / achievable, best / achievable, final < p.paper_best_change_pct()


def main(argv: list[str]) -> int:
    labels = argv or list(VARIANTS)
    print("SIMULATED | variant | median fraction | best evaluated (median) | runs beating paper's best")
    for label in labels:
        name, options, loop = VARIANTS[label]
        tasks = [(i, s, name, options, loop) for i in range(10) for s in range(3)]
        with ProcessPoolExecutor(2) as ex:
            res = np.array(list(ex.map(one, tasks)), dtype=float)
        print(f"| {label} | {np.median(res[:, 0]):.2f} | {np.median(res[:, 1]):.2f} | "
              f"{100 * np.mean(res[:, 2]):.0f} % |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
