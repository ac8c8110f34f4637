"""Optimiser settings measured on the issue's benchmark cohort (SIMULATED), for docs/optimize.md.

    python scripts/optimize_variants.py                 # every variant below (~15 min, 2 cores)
    python scripts/optimize_variants.py --new           # the second group only
    python scripts/optimize_variants.py "cma best"      # one variant by its label

Each variant runs 10 landscape participants x 3 seeds x 30 walking minutes (2-min bouts,
re-measurement of the incumbent every 4 candidates unless said; the first group with the
settings before the drift model and the population prior, the second with them and with a
drift law that differs from the participant model's) and prints the median
fraction of the achievable reduction reached by the final incumbent (TRUE, fully adapted,
as in the benchmark), the median of the best fraction among the evaluated profiles (what a
perfect pick from the same bouts would reach), and the share of runs beating the paper's
best grid condition. The optimiser never sees the true values.
"""

from __future__ import annotations

import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

OLD = {"adaptation": "remeasure"}  # the defaults before the drift model and the prior
VARIANTS = {
    # before the drift model and the population prior (adaptation remeasure, no prior)
    "bo": ("bo", {"prior": False}, OLD),
    "bo lowest latest estimate": ("bo", {"recommend_from": "observed", "prior": False}, OLD),
    "bo posterior minimum": ("bo", {"recommend_from": "posterior", "prior": False}, OLD),
    "bo posterior minimum, 90-s bouts": ("bo", {"recommend_from": "posterior", "prior": False}, {**OLD, "bout": 90.0}),
    "bo length scale >= 0.2": ("bo", {"length_scale_min": 0.2, "prior": False}, OLD),
    "bo length scale >= 0.2, 8 Sobol": ("bo", {"length_scale_min": 0.2, "n_initial": 8, "prior": False}, OLD),
    "bo 10 Sobol": ("bo", {"n_initial": 10, "prior": False}, OLD),
    "bo re-measure every 6": ("bo", {"prior": False}, {**OLD, "every": 6}),
    "bo no time input": ("bo", {"drift": False, "prior": False}, OLD),
    "cma mean": ("cma", {"incumbent": "mean", "prior": False}, OLD),
    "cma best": ("cma", {"incumbent": "best", "prior": False}, OLD),
    "cma best, re-measure every 8": ("cma", {"incumbent": "best", "prior": False}, {**OLD, "every": 8}),
    "cma best, no re-measurement": ("cma", {"incumbent": "best", "prior": False}, {**OLD, "every": 10_000}),
    "cma best, step 0.35": ("cma", {"incumbent": "best", "sigma0": 0.35, "prior": False}, OLD),
    "cma best, population 6": ("cma", {"incumbent": "best", "popsize": 6, "prior": False}, OLD),
    "cma mean, population 4, step 0.3": ("cma", {"incumbent": "mean", "popsize": 4, "sigma0": 0.3, "prior": False}, OLD),
    "random": ("random", {"prior": False}, OLD),
    # the drift model and the prior (defaults now), and a mis-specified drift law
    "cma drift + prior": ("cma", {}, {}),
    "cma drift + prior, drift f0 0.9": ("cma", {}, {"drift": {"naive_fraction": 0.9}}),
    "cma drift + prior, drift f0 0.6": ("cma", {}, {"drift": {"naive_fraction": 0.6}}),
    "cma drift + prior, drift tau x 2": ("cma", {}, {"drift": {"tau_s": 2 * 109 * 60 / 3}}),
    "cma drift + prior, drift tau / 2": ("cma", {}, {"drift": {"tau_s": 109 * 60 / 6}}),
    "cma drift + prior, drift model told of 2 h of earlier training (wrongly)": ("cma", {}, {"drift": {"prior_assisted_s": 7200.0}}),
    "bo drift + prior": ("bo", {}, {}),
    "bo drift + prior, prior width 1 SD": ("bo", {"prior_width": 1.0}, {}),
}


def one(args) -> tuple[float, float, bool]:
    i, seed, name, options, loop = args
    from threadpoolctl import threadpool_limits

    from hipexo.optimize import make_optimizer
    from hipexo.optimize.bouts import BoutPolicy
    from hipexo.optimize.drift import DriftModel
    from hipexo.optimize.loop import LoopConfig, run_session
    from hipexo.optimize.space import Space
    from hipexo.optimize.virtual import VirtualSource
    from hipexo.twin.landscape import make_landscape_cohort

    with threadpool_limits(1):
        p = make_landscape_cohort(10, 0)[i]
        space = Space.build(["onset", "peak", "end", "mag"])
        cfg = LoopConfig(budget_s=1800.0, policy=BoutPolicy("fixed", loop.get("bout", 120.0)),
                         remeasure_every=loop.get("every", 4), adaptation=loop.get("adaptation", "drift"),
                         drift_model=DriftModel(**loop.get("drift", {})))
        rows, _ = run_session(space, make_optimizer(name, space, seed, **options),
                              VirtualSource(p, seed), cfg)
        achievable = p.achievable_change_pct()
        final = rows[-1]["incumbent_true_change_adapted_pct"]
        best = min(r["true_change_adapted_pct"] for r in rows[1:])
        return final / achievable, best / achievable, final < p.paper_best_change_pct()


def main(argv: list[str]) -> int:
    labels = argv or list(VARIANTS)
    if argv == ["--new"]:
        labels = list(VARIANTS)[list(VARIANTS).index("cma drift + prior"):]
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
