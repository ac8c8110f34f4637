"""`hipexo optimize` below the command line: settings -> one session or a cohort benchmark.

`run(settings)` is what the command calls: a live session (`hipexo.optimize.live`), a
virtual one on a landscape participant (SIMULATED), or with `cohort` a benchmark of a
participant model (`hipexo.optimize.benchmark`, a built-in family or a lab's FILE.py).
The plan of a session (its space, loop configuration, optimiser and prior) is
`hipexo.optimize.plan`'s, shared with the live mode and `--resume`; every output carries the
prior's provenance.
"""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

import pandas as pd
from threadpoolctl import threadpool_limits

from hipexo.config import defaults as D
from hipexo.errors import InputError
from hipexo.io.config_files import read_config_file
from hipexo.io.paths import output_dir
from hipexo.optimize import OPTIMIZERS, store
from hipexo.optimize.benchmark import run_benchmark, tasks_for
from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.figures import benchmark_figure, convergence_figure
from hipexo.optimize.live import run_live
from hipexo.optimize.loop import ADAPTATION, run_session
from hipexo.optimize.plan import PRIOR_CHOICES, participant, resolve_prior, session_plan
from hipexo.optimize.protocol import load_participant_model
from hipexo.optimize.report import session_summary
from hipexo.optimize.resume_format import read_resume
from hipexo.optimize.space import (
    PARAMS,
    parse_params,
)
from hipexo.optimize.virtual import VirtualSource


def _split(text: str | None, default: str) -> list[str]:
    return [v.strip() for v in (text or default).split(",") if v.strip()]


def check(s: dict) -> dict:
    """Settings checked once, defaults filled in (one-line InputError otherwise)."""
    s = dict(s)
    s["optimizers"] = _split(s.get("optimizer"), D.OPTIMIZE_DEFAULT_OPTIMIZER)
    s["adaptations"] = _split(s.get("adaptation"), D.OPTIMIZE_ADAPTATION)
    s["priors"] = _split(s.get("prior"), "off")
    for n in s["optimizers"]:
        if n not in OPTIMIZERS:
            raise InputError(f"unknown optimizer {n!r}; choose from {', '.join(OPTIMIZERS)}")
    for a in s["adaptations"]:
        if a not in ADAPTATION:
            raise InputError(f"unknown --adaptation {a!r}; choose {', '.join(ADAPTATION)}")
    for v in s["priors"]:
        if v not in PRIOR_CHOICES:
            raise InputError(f"--prior must be off or simulated, not {v!r}")
    if not 1.0 <= s["budget_s"] / 60.0 <= 24 * 60:
        raise InputError(f"--budget-min must be 1-1440, got {s['budget_s'] / 60.0:g}")
    if not 0.0 <= s.get("assisted_before_s", 0.0) <= 6e6:
        raise InputError(f"--assisted-before-min must be 0-100000, got {s['assisted_before_s'] / 60.0:g}")
    if not 1 <= s.get("remeasure_every", D.OPTIMIZE_REMEASURE_EVERY) <= 100:
        raise InputError("--remeasure-every must be 1-100")
    BoutPolicy(s["bout_policy"], s["bout_s"])
    if s.get("cohort") is None:
        if len(s["optimizers"]) != 1:
            raise InputError("--optimizer takes one name outside --cohort")
        if len(s["adaptations"]) != 1 or len(s["priors"]) != 1:
            raise InputError("--adaptation and --prior take one value outside --cohort")
        if s.get("participant_model"):
            raise InputError("--participant-model is for a benchmark: give --cohort N")
        s["optimizer"], s["adaptation"], s["prior"] = s["optimizers"][0], s["adaptations"][0], s["priors"][0]
    if s.get("prior_from") and any(v != "off" for v in s["priors"]):
        raise InputError("--prior-from and --prior simulated exclude each other")
    return s


def run(s: dict) -> tuple[dict, str]:
    """(result, title) of `hipexo optimize` with settings `s` (the command's flags)."""
    s = check(s)
    if s.get("cohort") is not None:
        return run_cohort(s), f"hipexo optimize benchmark ({D.SIMULATED_LABEL})"
    if (s.get("console") or s.get("console_port") is not None) and s["device"] is None and s["resume"] is None:
        raise InputError("--console needs a live session (--device sim|udp://HOST:PORT)")
    if s.get("console_port") is not None and not s.get("console"):
        raise InputError("--console-port needs --console")
    if s.get("console_port") is not None and not 0 <= s["console_port"] <= 65535:
        raise InputError(f"--console-port must be 0-65535, got {s['console_port']}")
    if s.get("config_file") is not None:
        if s["device"] is None:
            raise InputError("--config needs a live session (--device sim|udp://HOST:PORT)")

        s["file_config"] = read_config_file(Path(s["config_file"]))
    rows = []
    if s["resume"] is not None:
        stored, rows = read_resume(s["resume"])  # the folder checked as a file format
        # the link's security is the resuming command's decision, as is its console
        s = {**stored, "budget_s": max(stored["budget_s"], s["budget_s"]), "console": s.get("console"),
             "console_port": s.get("console_port"), "key_file": s.get("key_file"),
             "allow_keyless": bool(s.get("allow_keyless")), "out": s["resume"]}
    else:
        s["prior_resolved"] = resolve_prior(s["prior"], s.get("prior_from"))
    if s["device"] is None and (s.get("key_file") is not None or s.get("allow_keyless")):
        raise InputError("--key-file and --allow-keyless apply to a live session over the bridge (--device udp://...)")
    folder = _folder(s["out"])
    if s["device"] is not None:
        result = run_live(s, folder, rows)
    else:
        result = run_virtual(s, folder, rows)
    result["prior"] = _provenance(s.get("prior_resolved"))
    return result, f"hipexo optimize ({D.SIMULATED_LABEL})" if result["simulated"] else "hipexo optimize"


def _folder(out) -> Path:
    """The output folder: `out`, else runs/optimize-<timestamp>/ (created, checked)."""
    return output_dir(Path(out) if out is not None else Path("runs") / f"optimize-{datetime.now():%Y%m%d-%H%M%S}")


def _provenance(prior: dict | None) -> str | None:
    return None if prior is None else prior.get("provenance", "a prior of unknown origin")


def run_virtual(s: dict, folder: Path, rows: list[dict]) -> dict:
    """A session on a landscape participant (SIMULATED), files after every bout."""
    p = participant(s["participant"], s["cohort_seed"])
    if s.get("mass") is not None:
        raise InputError("--mass applies to live mode; a virtual participant has its own mass")
    space, cfg, opt = session_plan(s, p.base.body_mass_kg)
    source = VirtualSource(p, s["seed"])
    store.write_session(folder, {**s, "space": space.describe(), "simulated": True, "label": D.SIMULATED_LABEL})

    def on_row(rs):
        store.write_rows(folder, rs, simulated=True)
        store.write_progress(folder, rs, simulated=True)

    with threadpool_limits(1):
        rows, ending = run_session(space, opt, source, cfg, rows, on_row=on_row)
    extra = {**source.summary(), "participant": p.base.participant, "optimizer": s["optimizer"], "out": folder}
    convergence_figure(rows, folder / "convergence.png",
                       f"hipexo optimize {s['optimizer']} on {p.base.participant} (seed {s['seed']})",
                       extra["achievable_change_pct"], extra["paper_best_change_pct"])
    summary = session_summary(rows, True, ending, extra)
    summary["prior"] = _provenance(s.get("prior_resolved"))
    store.write_json(folder / "summary.json", summary)
    store.write_json(folder / "incumbent.json", summary["best"])
    return summary


def run_cohort(s: dict) -> dict:
    """The benchmark: every (optimiser, adaptation, prior, participant, seed) of a model."""
    n, seeds = s["cohort"], s["seeds"]
    if not 1 <= n <= 200 or not 1 <= seeds <= 100:
        raise InputError("--cohort must be 1-200 and --seeds 1-100")
    names = parse_params(s["params"])
    model = load_participant_model(s.get("participant_model") or "landscape")
    model.cohort(n, s["cohort_seed"])  # checked once, before any process starts
    folder = _folder(s["out"])
    priors = []
    for v in s["priors"]:
        priors.append(resolve_prior(v, s.get("prior_from")) if v != "off" or s.get("prior_from") else None)
    short = {v: k for k, v in PARAMS.items()}
    tasks = tasks_for(n, seeds, s["optimizers"], s["budget_s"], bout_s=s["bout_s"], policy=s["bout_policy"],
                      adaptations=tuple(s["adaptations"]), priors=tuple(priors), cohort_seed=s["cohort_seed"],
                      remeasure_every=s.get("remeasure_every", D.OPTIMIZE_REMEASURE_EVERY),
                      params=tuple(short[f] for f in names), model=str(model.path))
    result = run_benchmark(tasks, workers=s["workers"], scheduler=s.get("scheduler"))
    runs = [{k: v for k, v in r.items() if k != "trajectory"} for r in result["runs"]]
    (folder / "benchmark_runs.csv").write_text(f"# {D.SIMULATED_LABEL}\n" + pd.json_normalize(runs).to_csv(index=False))
    benchmark_figure(result, folder / "benchmark.png")
    summary = {
        "default_optimizer": D.OPTIMIZE_DEFAULT_OPTIMIZER, "cohort_seed": s["cohort_seed"],
        "bounds": {k: list(v) for k, v in D.OPTIMIZE_BOUNDS.items()},
        "bounds_note": "each run's `bounds` is this box with the magnitude capped at that wearer's device "
                       "ceiling (the controller's fuse rule, hipexo.control.limits)",
        "participant_model": {"name": model.name, "path": str(model.path)},
        "prior": sorted({str(_provenance(p)) for p in priors}) if any(priors) else None,
        "optimizers": result["optimizers"], "cohort": n, "seeds": seeds, "budget_min": s["budget_s"] / 60.0,
        "runs": [{"participant": r["participant"], "seed": r["seed"], "optimizer": r["optimizer"],
                  "label": r["label"], "adaptation": r["adaptation"], "recommended": r["recommended"],
                  "bounds": r["bounds"], "assisted_walking_s": r["assisted_walking_s"], "walking_min": r["walking_min"],
                  "fraction_of_achievable": r["fraction_of_achievable"],
                  "achievable_change_pct": r["achievable_change_pct"],
                  "recommended_change_pct": r["recommended_change_pct"]} for r in runs],
        "wall_s": result["wall_s"], "simulated_walking_s": result["simulated_walking_s"],
        "speedup": result["speedup"], "simulated": True, "label": D.SIMULATED_LABEL, "out": folder,
    }
    store.write_json(folder / "benchmark.json", summary)
    return summary

