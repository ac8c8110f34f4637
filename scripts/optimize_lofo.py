"""Choose hipexo optimize's defaults by leave-one-family-out and publish the table (SIMULATED).

    python scripts/optimize_lofo.py            # 10 families x 10 participants x 3 seeds x 30 min
    python scripts/optimize_lofo.py --quick    # 2 participants x 1 seed (a check of the script)
    python scripts/optimize_lofo.py --from runs/optimize-lofo.json   # re-render a finished run
    python scripts/optimize_lofo.py --workers 2                      # two processes (same numbers)

Every candidate configuration of hipexo (optimiser, adaptation handling, bout length,
re-measures, CMA-ES's incumbent and sampling; no prior: a prior is never a default) and the
peers (plain pycma with Zhang et al. 2017's settings, optuna's TPE with its defaults, the
paper's grid) run the same sessions on every built-in participant family
(`hipexo.optimize.protocol.FAMILIES`, cohort seed 0), scored from the recommended profile
on each family's own truth at the end of the session. The selection rule is maximin: the
configuration whose worst family is best. Leave-one-family-out: for each family F the rule
is applied to the other families only, and the configuration it picks is scored on F; the
worst of those held-out scores is what the selection is judged by. The default is the
rule applied to all families but `HELD_OUT`, the held-out families (each written before any
optimiser ran on it): they choose nothing, and their columns are the score of every
configuration on people no selection saw. Replaces the part of docs/optimize.md between the
`lofo:start` and `lofo:end` markers (run it with `nice -n 10`; one process).
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from hipexo.optimize.benchmark import Task, run_benchmark  # noqa: E402
from hipexo.optimize.protocol import FAMILIES  # noqa: E402

#: scored, never selected on, each written before any optimiser ran on it: poggensee2021 (its
#: score with the nine-family default, 0.33, was seen before the candidates marked "paper
#: start", "(end, mag)", "sigma" and "pop 4" were added); ingraham2022 (by a session that had
#: seen no optimiser's score on any family); young2017 (by a session that saw the score table
#: by accident; its constants calibrate to Young 2017's group-best share, no score); ding2016
#: (by a session that opened no family, no score and no default box, after the candidates
#: below were fixed: the one check of this table nobody could have tuned on)
HELD_OUT = ("poggensee2021", "ingraham2022", "young2017", "ding2016")
SELECTING = [f for f in FAMILIES if f not in HELD_OUT]

DOC = ROOT / "docs" / "optimize.md"
START, END = "<!-- lofo:start -->", "<!-- lofo:end -->"
MIRROR = {"mirrors": "pycma"}  # mirrored sampling, pycma's own count (2 of 8), unconditional
ALL = {"mirrors": "all"}  # every sample of a generation in a mirrored pair (4 of 8)


def cma(incumbent: str, mirrors: str = "none", popsize: int | None = None, start: str = "centre",
        sigma0: float = 0.25, **cma_options) -> dict:
    return {"cma": {"incumbent": incumbent, "mirrors": mirrors, "popsize": popsize, "start": start,
                    "sigma0": sigma0, "cma_options": cma_options}}


EM = ("end", "mag")  # the paper's two parameters (onset and peak held at its 90 % and 17 %)


#: hipexo's candidates: label -> Task fields (every one spelt out, independent of the defaults)
CANDIDATES = {
    "cma, best, trend, 120 s": dict(optimizer="cma", adaptation="trend", bout_s=120.0, extra=cma("best")),
    "cma, best, remeasure, 120 s": dict(optimizer="cma", adaptation="remeasure", bout_s=120.0, extra=cma("best")),
    "cma, best, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("best")),
    "cma, mean, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean")),
    "cma, mean, mirrored, none, 150 s": dict(optimizer="cma", adaptation="none", bout_s=150.0, extra=cma("mean", **MIRROR)),
    "cma, mean, mirrored, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", **MIRROR)),
    "cma, mean, mirrored, remeasure, 180 s": dict(optimizer="cma", adaptation="remeasure", bout_s=180.0, extra=cma("mean", **MIRROR)),
    "cma, mean, mirrored, trend, 180 s": dict(optimizer="cma", adaptation="trend", bout_s=180.0, extra=cma("mean", **MIRROR)),
    "cma, mean, all mirrored, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", **ALL)),
    "cma, mean, all mirrored, remeasure, 180 s": dict(optimizer="cma", adaptation="remeasure", bout_s=180.0, extra=cma("mean", **ALL)),
    "cma, mean, all mirrored, none, 200 s": dict(optimizer="cma", adaptation="none", bout_s=200.0, extra=cma("mean", **ALL)),
    "cma, mean, all mirrored, none, 180 s, paper start": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", start="paper", **ALL)),
    "cma (end, mag), mean, all mirrored, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, params=EM, extra=cma("mean", **ALL)),
    "cma (end, mag), mean, all mirrored, none, 120 s": dict(optimizer="cma", adaptation="none", bout_s=120.0, params=EM, extra=cma("mean", **ALL)),
    "cma (end, mag), mean, all mirrored, none, 180 s, paper start": dict(optimizer="cma", adaptation="none", bout_s=180.0, params=EM, extra=cma("mean", start="paper", **ALL)),
    # pycma caps every std at a third of the box (its maxstd_boundrange): 0.35 and 0.45 sample alike
    "cma, mean, all mirrored, sigma 0.33, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", sigma0=0.33, **ALL)),
    # added before the fourth held-out family was written (issue 24, 2026-12-24); seen on the
    # first three held-out families, as every candidate here now is
    "cma, mean, all mirrored, sigma 0.2, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", sigma0=0.2, **ALL)),
    "cma, mean, all mirrored, sigma 0.15, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", sigma0=0.15, **ALL)),
    "cma, mean, all mirrored, pop 4, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", popsize=4, **ALL)),
    "cma (peak, end, mag), mean, all mirrored, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, params=("peak", "end", "mag"), extra=cma("mean", **ALL)),
    "cma, mean, all mirrored, remeasure, 200 s": dict(optimizer="cma", adaptation="remeasure", bout_s=200.0, extra=cma("mean", **ALL)),
    "cma, mean, mirrored, pop 6, none, 240 s": dict(optimizer="cma", adaptation="none", bout_s=240.0, extra=cma("mean", popsize=6, **MIRROR)),
    "cma, mean, pop 9, mu 3, none, 180 s": dict(optimizer="cma", adaptation="none", bout_s=180.0, extra=cma("mean", popsize=9, CMA_mu=3)),
    "bo, none, 180 s": dict(optimizer="bo", adaptation="none", bout_s=180.0),
    "random, 180 s": dict(optimizer="random", adaptation="none", bout_s=180.0),
}
#: the peers and the paper's protocol, each with its own published settings
PEERS = {
    "peer: pycma as Zhang 2017 (120 s)": dict(optimizer="pycma", adaptation="none", bout_s=120.0),
    "peer: optuna TPE, defaults (120 s)": dict(optimizer="tpe", adaptation="none", bout_s=120.0),
    "peer: optuna TPE, defaults (180 s)": dict(optimizer="tpe", adaptation="none", bout_s=180.0),
    "the paper's grid (42 min)": dict(optimizer="grid", adaptation="none", bout_s=240.0),
}


def maximin(cells: dict, configs: list[str], families: list[str]) -> str:
    return max(configs, key=lambda c: (min(cells[c][f] for f in families), np.mean([cells[c][f] for f in families])))


def lofo(cells: dict, configs: list[str], families: list[str]) -> dict:
    picks = {f: maximin(cells, configs, [g for g in families if g != f]) for f in families}
    held = {f: cells[picks[f]][f] for f in families}
    return {"picks": picks, "held_out": held, "worst_held_out": min(held.values()),
            "default": maximin(cells, configs, families)}


def run(n: int, seeds: int, budget_min: float = 30.0, workers: int = 1) -> dict:
    tasks = []
    for label, kw in {**CANDIDATES, **PEERS}.items():
        for fam in FAMILIES:
            for i in range(n):
                for s in range(seeds):
                    tasks.append(Task(i, s, budget_s=60.0 * budget_min, n_participants=n, model=fam, label=label, **kw))
    t0 = time.perf_counter()
    res = run_benchmark(tasks, workers=workers)
    cells: dict = {}
    for label in {**CANDIDATES, **PEERS}:
        for fam in FAMILIES:
            fr = [r["fraction_of_achievable"] for r in res["runs"] if r["label"] == label and r["model"] == fam]
            fr = [v for v in fr if math.isfinite(v)]
            cells.setdefault(label, {})[fam] = float(np.median(fr)) if fr else math.nan
    return {"cells": cells, "wall_s": time.perf_counter() - t0, "runs": len(res["runs"]),
            "walking_h": res["simulated_walking_s"] / 3600.0, **lofo(cells, list(CANDIDATES), SELECTING)}


def table(out: dict, command: str, n: int, seeds: int) -> str:
    fams = list(FAMILIES)
    cells, default = out["cells"], out["default"]
    lines = [
        f"Command: `{command}` (SIMULATED; {len(fams)} families x {n} participants x {seeds} seeds x 30 min, "
        f"{out['runs']} sessions, {out['walking_h']:.0f} h of simulated walking; cohort seed 0). Cells: median "
        "fraction of the achievable reduction of the recommended profile, on the family's own truth at the end "
        "of the session.",
        "",
        "| configuration | " + " | ".join(fams) + " | worst family |",
        "|---|" + "---|" * (len(fams) + 1),
    ]
    lines[2] = lines[2].replace(" | worst family |", " | worst family (selecting) |")
    for f in HELD_OUT:
        lines[2] = lines[2].replace(f" {f} |", f" {f} (held out) |")
    sel = SELECTING
    for label in {**CANDIDATES, **PEERS}:
        row = cells[label]
        name = f"**{label} (default)**" if label == default else label
        lines.append(f"| {name} | " + " | ".join(f"{row[f]:.2f}" for f in fams)
                     + f" | {min(row[f] for f in sel):.2f} |")
    lines += ["", f"Leave-one-family-out (the maximin rule on the other {len(sel) - 1} selecting families, scored "
              "on the one left out):", "",
              "| family left out | configuration chosen without it | its score on the family left out |", "|---|---|---|"]
    for f in sel:
        lines.append(f"| {f} | {out['picks'][f]} | {out['held_out'][f]:.2f} |")
    lines += ["", f"Worst held-out family: **{out['worst_held_out']:.2f}**. The rule on all {len(sel)} selecting "
              f"families picks **{default}**, the default.",
              ""]
    for f in HELD_OUT:
        lines.append(f"Held-out family {f} (in no selection): the default reaches **{cells[default][f]:.2f}**; "
                     "the best configuration there, which nothing chose, "
                     + "{} ({:.2f}).".format(*max(((c, cells[c][f]) for c in cells), key=lambda x: x[1])))
    best_peer = {f: max(cells[p][f] for p in PEERS if p.startswith("peer")) for f in fams}
    plain = default.replace(", none,", ", remeasure,")  # the same configuration, re-measuring
    if plain in cells and plain != default:
        worse = [f for f in fams if cells[default][f] < cells[plain][f]]
        lines += ["", f"Against plain re-measurement ({plain}): the default is "
                  + ("at least as good on every family." if not worse else "worse on " + ", ".join(
                      f"{f} ({cells[default][f]:.2f} against {cells[plain][f]:.2f})" for f in worse) + ".")]
    behind = [f for f in fams if cells[default][f] < best_peer[f]]
    if behind:
        lines += ["", "Where the default is **not** at least as good as the best peer: " + ", ".join(
            f"{f} ({cells[default][f]:.2f} against {best_peer[f]:.2f})" for f in behind) + "."]
    else:
        lines += ["", "The default is at least as good as the best peer on every family."]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    workers = int(argv[argv.index("--workers") + 1]) if "--workers" in argv else 1
    n, seeds = (2, 1) if quick else (10, 3)
    if "--from" in argv:  # the saved result of a full run
        out = json.loads(Path(argv[argv.index("--from") + 1]).read_text())
    else:
        out = run(n, seeds, workers=workers)
    command = "nice -n 10 python scripts/optimize_lofo.py" + (" --quick" if quick else "")
    text = table(out, command, n, seeds)
    print(text)
    if "--from" not in argv:
        (ROOT / "runs").mkdir(exist_ok=True)
        (ROOT / "runs" / "optimize-lofo.json").write_text(json.dumps(out, indent=1) + "\n")
    if not quick:
        doc = DOC.read_text()
        head, _, rest = doc.partition(START)
        _, _, tail = rest.partition(END)
        DOC.write_text(f"{head}{START}\n{text}\n{END}{tail}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
