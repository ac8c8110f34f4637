"""Which parameter of the final incumbent loses most of the achievable reduction (SIMULATED).

    python scripts/optimize_diagnose.py random                  # or cma, bo (the defaults now)
    python scripts/optimize_diagnose.py cma remeasure off       # the settings before the drift
                                                                # model and the prior

For 10 landscape participants x 3 seeds x 30 min (the benchmark's sessions, default
settings) prints the median true fraction of the achievable reduction (fully adapted) of the
final incumbent, then the same with one parameter at a time set to the participant's true
adapted optimum (a diagnostic with the truth, never a method), and the median ratio of the
incumbent's magnitude to the adapted optimum's.
"""

from __future__ import annotations

import math
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

FIELDS = ["onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg"]


def one(args) -> list[float]:
    i, seed, name, adaptation, prior = args
    from threadpoolctl import threadpool_limits

    from hipexo.optimize import make_optimizer
    from hipexo.optimize.loop import LoopConfig, run_session
    from hipexo.optimize.space import Space
    from hipexo.optimize.virtual import VirtualSource
    from hipexo.twin.landscape import make_landscape_cohort

    with threadpool_limits(1):
        p = make_landscape_cohort(10, 0)[i]
        space = Space.build(["onset", "peak", "end", "mag"])
        opt = make_optimizer(name, space, seed, prior=prior == "on")
        src = VirtualSource(p, seed)
        run_session(space, opt, src, LoopConfig(budget_s=1800.0, adaptation=adaptation))
        achievable = p.achievable_change_pct()
        inc, best = space.profile(opt.recommend()), p.optimum(math.inf)
        out = [p.change_pct(src.delivered(inc), math.inf) / achievable]
        for f in FIELDS:
            q = inc.model_copy(update={f: getattr(best, f)})
            out.append(p.change_pct(src.delivered(q), math.inf) / achievable)
        out.append(inc.magnitude_nm_per_kg / best.magnitude_nm_per_kg)
        return out


def main(argv: list[str]) -> int:
    name = argv[0] if argv else "random"
    adaptation = argv[1] if len(argv) > 1 else "drift"
    prior = argv[2] if len(argv) > 2 else "on"
    with ProcessPoolExecutor(2) as ex:
        r = np.array(list(ex.map(one, [(i, s, name, adaptation, prior) for i in range(10) for s in range(3)])))
    med = np.median(r, axis=0)
    print(f"SIMULATED {name}: fraction {med[0]:.2f}; with the true adapted onset {med[1]:.2f}, "
          f"peak {med[2]:.2f}, end {med[3]:.2f}, magnitude {med[4]:.2f}; "
          f"incumbent magnitude / adapted optimum {med[5]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
