"""Rescore a `hipexo optimize --participant-model FILE.py --json` output outside hipexo (SIMULATED).

    hipexo optimize --cohort 10 --seeds 3 --participant-model M.py --json > out.json
    python scripts/optimize_rescore.py M.py out.json

What a lab does with its own truth, and nothing of hipexo's: `M.py` is loaded with importlib
(not hipexo's loader, not `hipexo.optimize.protocol.score`), `make_cohort(cohort, cohort_seed)`
is rebuilt, each run's participant is brought to the end of its session by walking the
recommended profile for the run's `assisted_walking_s` (exact for a model whose state is its
assisted walking time, as the built-in `ding2016`'s is; a model whose state depends on what
was walked needs its own replay), and the recommended profile is scored on the model's true
cost: (Power-Off - recommended) / (Power-Off - optimum within the run's `bounds`). Prints the
median fraction per optimiser and, per run, the largest difference from the fraction hipexo
reported beside it.
"""

from __future__ import annotations

import importlib.util
import json
import statistics
import sys

import numpy as np


def load(path: str):
    spec = importlib.util.spec_from_file_location("rescored_model", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def rescore(model_path: str, out: dict) -> list[dict]:
    """One dict per run: participant, seed, optimizer, fraction (this rescoring), reported."""
    mod = load(model_path)
    rows = []
    for run in out["runs"]:
        p = mod.make_cohort(out["cohort"], out["cohort_seed"])[run["participant"]]
        rec = run["recommended"]
        if run["assisted_walking_s"] > 0:
            p.measure(rec, run["assisted_walking_s"], np.random.default_rng(0))  # the clock only
        bounds = {k: tuple(v) for k, v in run["bounds"].items()}
        off = p.true_net_w_per_kg(None)
        best = p.true_net_w_per_kg(p.optimum(bounds))
        frac = (off - p.true_net_w_per_kg(rec)) / (off - best)
        rows.append({"participant": run["participant"], "seed": run["seed"], "optimizer": run["optimizer"],
                     "fraction": frac, "reported": run["fraction_of_achievable"]})
    return rows


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python scripts/optimize_rescore.py MODEL.py OUT.json", file=sys.stderr)
        return 2
    try:
        with open(argv[1]) as fh:
            out = json.load(fh)
        rows = rescore(argv[0], out)
    except (OSError, ValueError, KeyError, TypeError) as exc:  # a file that is not a --json output
        print(f"optimize_rescore: {argv[1]}: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    for name in sorted({r["optimizer"] for r in rows}):
        mine = [r for r in rows if r["optimizer"] == name]
        diff = max(abs(r["fraction"] - r["reported"]) for r in mine)
        print(f"{name}: {len(mine)} runs, median fraction of the achievable reduction "
              f"{statistics.median(r['fraction'] for r in mine):.3f} (rescored here; largest difference "
              f"from hipexo's own score {diff:.1e})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
