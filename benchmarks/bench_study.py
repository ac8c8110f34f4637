"""The whole virtual study (10 participants, the paper's full protocol, analysis, statistics,
figures, report) on this machine's cores. Goal: under a minute on 2 cores (under two for the
issue's acceptance). Reference: the simulated walking time of the study, so the ratio is the
wall time per simulated second (1 / speed-up over real time).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import pandas as pd

from benchmarks.harness import Result


def run() -> list[Result]:
    from hipexo.study.protocol import study_schedule
    from hipexo.study.runner import StudyOptions, run_study

    opts = StudyOptions(progress=False)
    schedule = study_schedule(opts.n_participants, opts.seed)
    walking = schedule[(schedule["kind"] != "rest") & schedule["measured"].astype(bool)]
    simulated_s = float(pd.to_numeric(walking["duration_s"]).sum())
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_study(Path(tmp) / "study", opts)
        wall_s = time.perf_counter() - t0
    return [
        Result("whole virtual study, 10 participants", wall_s, "s", reference=simulated_s,
               reference_name="simulated protocol time (s)", goal="goal < 60 s",
               passed=wall_s < 60.0),
    ]
