"""Regenerate the benchmark table and figure of docs/optimize.md (SIMULATED).

    python scripts/optimize_docs.py            # the issue's benchmark: 10 x 3 seeds x 30 min
    python scripts/optimize_docs.py --quick    # 5 participants x 1 seed (a check of the script)

Runs `hipexo optimize --cohort 10 --seeds 3 --optimizer cma,bo,grid,random --budget-min 30
--adaptation drift,remeasure,none --prior on,off`, writes docs/img/optimize_benchmark.png and replaces the part of
docs/optimize.md between the `benchmark:start` and `benchmark:end` markers with the table.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "optimize.md"
START, END = "<!-- benchmark:start -->", "<!-- benchmark:end -->"


def fmt(v, digits=2):
    if v is None:
        return "never (median)"
    return f"{v:.{digits}f}"


def table(res: dict, command: str) -> str:
    lines = [
        f"Command: `{command}` (SIMULATED; {res['cohort']} participants x {res['seeds']} seeds, "
        f"{res['simulated_walking_s'] / 3600:.1f} h of simulated walking in {res['wall_s']:.0f} s "
        f"wall time, {res['speedup']:.0f}x real time, on the loaded 2-core development VM).",
        "",
        "| optimiser | median fraction of achievable | runs beating paper's best | participants beating it (median of seeds) | median min to 80 % | median min to 95 % | median excess cost, J/kg | walking min |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, o in res["optimizers"].items():
        lines.append(
            f"| {name} | {fmt(o['median_fraction_of_achievable'])} | "
            f"{100 * o['share_beating_paper_best']:.0f} % | {o['participants_beating_paper_best']}/{o['participants']} | "
            f"{fmt(o['median_minutes_to_80_pct'], 1)} | {fmt(o['median_minutes_to_95_pct'], 1)} | "
            f"{o['cumulative_excess_cost']:.0f} | {o['median_walking_min']:.0f} |"
        )
    prior = next(iter(res["optimizers"].values()))["median_prior_profile_fraction"]
    lines += ["", f"Reference without any search: the population prior's profile itself reaches a median "
              f"{prior:.2f} of the achievable reduction on the same participants (fully adapted)."]
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    out = ROOT / "runs" / "optimize-benchmark"
    n, seeds = (5, 1) if quick else (10, 3)
    args = ["optimize", "--cohort", str(n), "--seeds", str(seeds), "--optimizer", "cma,bo,grid,random",
            "--budget-min", "30", "--adaptation", "drift,remeasure,none", "--prior", "on,off",
            "--out", str(out), "--json"]
    command = "hipexo " + " ".join(a for a in args if a not in ("--out", str(out)))
    proc = subprocess.run([sys.executable, "-m", "hipexo", *args], capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        return proc.returncode
    res = json.loads(proc.stdout)
    img = ROOT / "docs" / "img"
    img.mkdir(exist_ok=True)
    shutil.copy(out / "benchmark.png", img / "optimize_benchmark.png")
    text = DOC.read_text()
    a, b = text.index(START) + len(START), text.index(END)
    DOC.write_text(text[:a] + "\n" + table(res, command) + "\n" + text[b:])
    print(table(res, command))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
