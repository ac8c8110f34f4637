"""The whole default virtual study (10 participants, the paper's full protocol, analysis,
statistics, figures, report) as `hipexo study` in a subprocess on this machine's cores.

Goals (issue 14): under 15 s wall on 2 cores (floor 20 s) and at most 100 MB on disk. The
reference is the simulated walking time of the study, so the ratio is the wall time per
simulated second (1 / speed-up over real time); user+sys CPU of all its processes is reported
beside it, since wall time depends on the other load of a shared machine.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pandas as pd

from benchmarks.harness import Result
from benchmarks.procs import BIN, folder_mb, run_command


def run_default(out: Path):
    return run_command([str(BIN / "hipexo"), "study", "--out", str(out), "--json"], sample_s=0.5)


def run() -> list[Result]:
    from hipexo.study.protocol import study_schedule
    from hipexo.study.runner import StudyOptions

    opts = StudyOptions(progress=False)
    schedule = study_schedule(opts.n_participants, opts.seed)
    walking = schedule[(schedule["kind"] != "rest") & schedule["measured"].astype(bool)]
    simulated_s = float(pd.to_numeric(walking["duration_s"]).sum())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "study"
        load_before = os.getloadavg()[0]
        r = run_default(out)
        load_after = os.getloadavg()[0]
        assert r.returncode == 0
        size_mb = folder_mb(out)
        stages = json.loads(r.stdout)["timing"]["stages_s"]
    slow = ", ".join(f"{k} {v:.1f}" for k, v in stages.items() if k != "total" and v > 0.5)
    return [
        Result("whole virtual study, 10 participants, wall", r.wall_s, "s", simulated_s,
               "simulated protocol time (s)", "< 15 s (floor 20 s)", r.wall_s < 20.0),
        Result("whole virtual study, user+sys CPU", r.cpu_s, "s", r.wall_s, "wall",
               f"stages s: {slow}", None),
        # on a shared machine the wall time is not the idle one: CPU / cores is (an estimate,
        # reached only with both cores busy all along)
        Result("whole virtual study, idle-wall estimate CPU/2", r.cpu_s / 2.0, "s", None, "",
               f"estimate; load average {load_before:.1f} before, {load_after:.1f} after", None),
        Result("whole virtual study, on disk", size_mb, "MB", None, "", "<= 100 MB",
               size_mb <= 100.0),
        Result("whole virtual study, peak memory (all processes)", r.peak_rss_mb, "MB", None, "",
               "", None),
    ]
