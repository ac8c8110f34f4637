"""The optimiser benchmark: a participant model's cohort x seeds x optimisers, in parallel.

Each run is one session (`hipexo.optimize.loop.run_session`) on one participant of a
participant model (`hipexo.optimize.protocol`: a built-in family or a lab's FILE.py,
SIMULATED) with one optimiser configuration and one seed (the seed drives the optimiser and
the measurement noise; the cohort is always `make_cohort(n, cohort_seed)`, rebuilt fresh for
every run, since participants keep their own state). What a run reports is what anyone can
rescore: the `recommended` profile (what the session would give the wearer at its end) and
the assisted walking time; the figures of merit below come from the model's own truth at
the end of the session (`protocol.score`), which the optimiser never saw:

* fraction of the achievable reduction: (Power-Off - recommended) / (Power-Off - optimum
  within the bounds), all true net powers now;
* beating the paper's best grid condition (end 44.6 %, 0.11 Nm/kg) on the same participant;
* walking minutes after which the incumbent's fraction stays >= 80 % / 95 % (the incumbent's
  true change at each bout over the achievable change at the end).

The paper's grid runs its own protocol (ten 4-minute conditions after the Power-Off baseline,
42 walking minutes). Runs go to local processes (`workers`) or a Dask scheduler.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache

import numpy as np
from threadpoolctl import threadpool_limits

from hipexo.config import defaults as D
from hipexo.optimize import make_optimizer
from hipexo.optimize.baselines import grid_space
from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.loop import LoopConfig, run_session
from hipexo.optimize.prior import simulated_prior
from hipexo.optimize.protocol import ProtocolSource, load_participant_model, score
from hipexo.optimize.space import FIELDS, PARAMS, Space, device_ceiling_nm_per_kg
from hipexo.study.cluster import connect_client


@dataclass(frozen=True)
class Task:
    participant: int
    seed: int
    optimizer: str
    budget_s: float
    n_participants: int = 10
    cohort_seed: int = 0
    bout_s: float = D.OPTIMIZE_BOUT_S
    policy: str = "fixed"
    adaptation: str = D.OPTIMIZE_ADAPTATION
    remeasure_every: int = D.OPTIMIZE_REMEASURE_EVERY
    params: tuple[str, ...] = ("onset", "peak", "end", "mag")
    prior: dict | bool | None = field(default=None, hash=False)  # CMA-ES and BO start from it (True: SIMULATED)
    model: str = "landscape"  # a built-in family or a FILE.py (hipexo.optimize.protocol)
    label: str = ""  # the configuration's name in the tables ("" = made from the fields)
    extra: dict = field(default_factory=dict, hash=False)  # {optimizer: keyword options}


def minutes_to(walk_min: np.ndarray, frac: np.ndarray, level: float) -> float | None:
    """First walking minute after which `frac` stays >= `level` to the end (None: never)."""
    ok = frac >= level
    if not ok.size or not ok[-1]:
        return None
    bad = np.flatnonzero(~ok)
    return float(walk_min[0] if bad.size == 0 else walk_min[bad[-1] + 1])


@lru_cache(maxsize=16)
def _model(spec: str):
    return load_participant_model(spec)


def box(mass_kg: float) -> dict[str, tuple[float, float]]:
    """The search box for a wearer: `OPTIMIZE_BOUNDS`, the magnitude capped at the device
    ceiling (`device_ceiling_nm_per_kg`: the controller's fuse rule over the mass)."""
    b = {k: tuple(v) for k, v in D.OPTIMIZE_BOUNDS.items()}
    lo, hi = b["magnitude_nm_per_kg"]
    b["magnitude_nm_per_kg"] = (lo, min(hi, device_ceiling_nm_per_kg(mass_kg)))
    return b


def run_task(task: Task) -> dict:
    """One session; the recommended profile, its rescoring and the trajectory (plain types)."""
    t0 = time.perf_counter()
    model = _model(task.model)
    if task.prior is True:  # the SIMULATED prior.json

        task = replace(task, prior=simulated_prior())
    with threadpool_limits(1):  # one BLAS thread per run: the runs are the parallelism
        p = model.cohort(task.n_participants, task.cohort_seed)[task.participant]
        bounds = box(p.mass_kg)
        names = [PARAMS[n] for n in task.params]
        space = Space.build(names, {n: bounds[n] for n in names})
        grid = task.optimizer == "grid"
        if grid:
            space = grid_space(space)
        bout = D.OPTIMIZE_GRID_BOUT_S if grid else task.bout_s
        budget = D.OPTIMIZE_BASELINE_S + 10 * bout if grid else task.budget_s
        cfg = LoopConfig(budget_s=budget, policy=BoutPolicy("fixed" if grid else task.policy, bout),
                         adaptation=task.adaptation, remeasure_every=task.remeasure_every)
        opt = make_optimizer(task.optimizer, space, task.seed, prior=task.prior,
                             adaptation=task.adaptation, **task.extra.get(task.optimizer, {}))
        source = ProtocolSource(model, task.participant, p, task.seed)
        rows, _ = run_session(space, opt, source, cfg)
        last = rows[-1]
        recommended = {f: float(last[f"incumbent_now_{f}"]) for f in FIELDS}
        sc = score(model, task.participant, p, recommended, bounds)
        paper = 100.0 * (model.true_net(task.participant, p, dict(D.PAPER_BEST_PROFILE))
                         / sc["power_off_net_w_per_kg"] - 1.0)
    walk = np.array([r["walking_min"] for r in rows])
    inc = np.array([r.get("incumbent_true_change_now_pct", math.nan) for r in rows])
    ach = sc["achievable_change_pct"]
    frac = np.where(np.isfinite(inc) & (ach < 0), inc / ach, 0.0)
    frac[0] = 0.0  # after the baseline nothing is known yet
    return {
        **{k: v for k, v in asdict(task).items() if k not in ("extra", "prior")},
        "label": task.label or config_label(task),
        "prior": None if task.prior is None else task.prior.get("provenance", task.prior.get("source")),
        "recommended": recommended,
        "bounds": {k: list(v) for k, v in bounds.items()},  # this wearer's box: what `optimum` is taken in
        "assisted_walking_s": float(sum(r["bout_s"] for r in rows[1:] if r["magnitude_nm_per_kg"] > 0)),
        **{k: sc[k] for k in ("achievable_change_pct", "recommended_change_pct", "fraction_of_achievable", "optimum")},
        "paper_best_change_pct": paper,
        "beats_paper_best": bool(sc["recommended_change_pct"] < paper),
        "minutes_to_80_pct": minutes_to(walk, frac, 0.8),
        "minutes_to_95_pct": minutes_to(walk, frac, 0.95),
        "walking_min": float(walk[-1]),
        "evaluations": len(rows) - 1,
        "trajectory": {"walking_min": walk.tolist(), "fraction": frac.tolist()},
        "wall_s": time.perf_counter() - t0,
    }


def config_label(task: Task) -> str:
    """A configuration's name: the optimiser, then what differs from the defaults."""
    if task.optimizer in ("grid", "random", "pycma", "tpe"):
        return task.optimizer
    notes = [] if task.adaptation == D.OPTIMIZE_ADAPTATION else [f"adaptation {task.adaptation}"]
    notes += [] if task.bout_s == D.OPTIMIZE_BOUT_S else [f"{task.bout_s:g}-s bouts"]
    notes += [] if task.remeasure_every == D.OPTIMIZE_REMEASURE_EVERY else [f"re-measure every {task.remeasure_every}"]
    notes += [] if task.prior is None else ["prior"]
    return task.optimizer + (f" ({', '.join(notes)})" if notes else "")


def _median(values) -> float | None:
    """Median with None (never) ranked last; None when more than half never got there."""
    v = sorted(math.inf if x is None else float(x) for x in values)
    if not v:
        return None
    m = float(np.median(v))
    return None if math.isinf(m) else m


def aggregate(runs: list[dict]) -> dict:
    """Per configuration label: the figures of merit over its runs (a participant whose
    achievable reduction is nil is not scored: its fraction is undefined)."""
    out = {}
    for name in dict.fromkeys(r["label"] for r in runs):
        sel = [r for r in runs if r["label"] == name]
        fr = [r["fraction_of_achievable"] for r in sel if np.isfinite(r["fraction_of_achievable"])]
        out[name] = {
            "runs": len(sel), "scored_runs": len(fr),
            "median_fraction_of_achievable": float(np.median(fr)) if fr else math.nan,
            "share_beating_paper_best": float(np.mean([r["beats_paper_best"] for r in sel])),
            "median_minutes_to_80_pct": _median(r["minutes_to_80_pct"] for r in sel),
            "median_minutes_to_95_pct": _median(r["minutes_to_95_pct"] for r in sel),
            "median_walking_min": float(np.median([r["walking_min"] for r in sel])),
        }
    return out


def tasks_for(n: int, seeds: int, optimizers: list[str], budget_s: float, **kw) -> list[Task]:
    """Every (optimiser, adaptation, prior, participant, seed); the baselines and the peers
    run their own protocol (no re-measurement), once."""
    adaptations = kw.pop("adaptations", (D.OPTIMIZE_ADAPTATION,))
    priors = kw.pop("priors", (None,))
    out = []
    for name in optimizers:
        plain = name in ("grid", "random", "pycma", "tpe")
        for adaptation in ("none",) if plain else adaptations:
            for prior in (None,) if plain else priors:
                for i in range(n):
                    for s in range(seeds):
                        out.append(Task(i, s, name, budget_s, n_participants=n, adaptation=adaptation,
                                        prior=prior, **kw))
    return out


def run_benchmark(tasks: list[Task], workers: int = D.STUDY_WORKERS, scheduler: str | None = None) -> dict:
    """Run every task in parallel; returns {"runs": [...], "optimizers": {...}, timing}."""
    t0 = time.perf_counter()
    # the slowest first: Bayesian optimisation runs take several times a CMA-ES run
    ordered = sorted(tasks, key=lambda t: t.optimizer != "bo")
    if scheduler:
        with connect_client(scheduler) as client:
            runs = client.gather(client.map(run_task, ordered, pure=False))
    elif workers <= 1:
        runs = [run_task(t) for t in ordered]
    else:
        with ProcessPoolExecutor(workers) as ex:
            runs = list(ex.map(run_task, ordered, chunksize=1))
    runs = sorted(runs, key=lambda r: (r["model"], r["label"], r["participant"], r["seed"]))
    wall = time.perf_counter() - t0
    walked = sum(r["walking_min"] for r in runs) * 60.0
    return {"optimizers": aggregate(runs), "runs": runs, "wall_s": wall,
            "simulated_walking_s": walked, "speedup": walked / wall if wall > 0 else None}
