"""Cohort scale: trials per second with 1 and 2 local workers, and a 100-participant virtual
study (peak memory of the whole process tree, statistics equal to a warm-cache rerun).

Trials/s: the same 24 trial tasks (2 participants, the full protocol's durations) with
``--workers 1`` and ``--workers 2``; the ratio is the parallel speed-up (ideal 2 on 2 idle
cores). The cohort study runs ``hipexo study --participants 100`` as a subprocess at
``HIPEXO_BENCH_COHORT_SCALE`` (default 1, the paper's protocol: ~35 simulated hours) and again
into the same folder with every trial cached. Goals (issue 14): peak memory < 2 GB, the
rerun's statistics identical.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

from benchmarks.harness import Result
from benchmarks.procs import BIN, run_command

STATS_KEYS = ("model", "biomech_models", "paired_tests", "conditions", "best_condition")


def _trials_per_s(workers: int, tmp: Path) -> float:
    import pandas as pd

    from hipexo.study.execution import run_tasks
    from hipexo.study.runner import StudyOptions, _trial_tasks, prepare_virtual, trial_task

    out = tmp / f"w{workers}"
    opts = StudyOptions(n_participants=2, workers=workers, progress=False)
    root, cohort, schedule, info = prepare_virtual(out, opts)
    parts = pd.read_csv(root / "participants.csv", dtype={"participant": str}).set_index("participant")
    tasks = _trial_tasks(root, out, schedule, parts, info, cohort, opts.seed)
    t0 = time.perf_counter()
    run_tasks(trial_task, tasks, opts, "bench")
    return len(tasks) / (time.perf_counter() - t0)


def run_cohort(n: int, scale: float, out: Path):
    argv = [str(BIN / "hipexo"), "study", "--participants", str(n), "--time-scale", str(scale),
            "--out", str(out), "--json"]
    return run_command(argv, sample_s=0.5)


def run() -> list[Result]:
    from hipexo.twin.trial import run_trial

    run_trial(duration_s=2.0)  # compiled before the pool forks
    scale = float(os.environ.get("HIPEXO_BENCH_COHORT_SCALE", "1"))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        one = _trials_per_s(1, tmp)
        two = _trials_per_s(2, tmp)
        cold = run_cohort(100, scale, tmp / "cohort")
        warm = run_cohort(100, scale, tmp / "cohort")
    assert cold.returncode == 0 and warm.returncode == 0
    a, b = json.loads(cold.stdout), json.loads(warm.stdout)
    same = all(json.dumps(a[k], sort_keys=True) == json.dumps(b[k], sort_keys=True)
               for k in STATS_KEYS)
    trials = a["timing"]["trials_run"]
    return [
        Result("cohort: trials/s, 1 worker (full-length trials)", one, "1/s", None, "", "", None),
        Result("cohort: trials/s, 2 workers", two, "1/s", one, "1 worker", "", None),
        Result(f"cohort: 100 participants (x{scale:g}), wall", cold.wall_s, "s", None, "",
               f"{trials} trials, {cold.cpu_s:.0f} s user+sys", None),
        Result("cohort: 100 participants, peak memory (all processes)", cold.peak_rss_mb, "MB",
               None, "", "< 2000 MB", cold.peak_rss_mb < 2000),
        Result("cohort: warm-cache rerun, wall", warm.wall_s, "s", cold.wall_s, "cold run",
               "statistics identical" + ("" if same else " (DIFFER)"),
               same and b["timing"]["trials_cached"] == trials),
    ]
