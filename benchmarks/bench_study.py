"""The whole default virtual study (10 participants, the paper's full protocol, analysis,
statistics, figures, report) as `hipexo study` in a subprocess on this machine's cores.

Goals (issue 14): under 15 s wall on 2 cores (floor 20 s) and at most 100 MB on disk. The
reference is the simulated walking time of the study, so the ratio is the wall time per
simulated second (1 / speed-up over real time); user+sys CPU of all its processes is reported
beside it, since wall time depends on the other load of a shared machine.

`trial_split` measures, in this process and in CPU time, what a trial costs after the twin
(`run_trial`): belt kinetics, moments, writing the recordings (the issue's ``write_s``) and
their biomechanics (``biomech_s``), per trial over a sample of the default study's tasks,
against the twin's own CPU time in the same trials (the reference).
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


def _default_tasks(out: Path) -> list[dict]:
    """The default study's trial tasks, as its runner hands them to the workers."""
    import hipexo.study.runner as runner

    captured: list[dict] = []

    class _Stop(Exception):
        pass

    def capture(fn, todo, *args, **kwargs):
        captured.extend(todo)
        raise _Stop

    real = runner.run_tasks
    runner.run_tasks = capture
    try:
        runner.run_study(out, runner.StudyOptions(progress=False))
    except _Stop:
        pass
    finally:
        runner.run_tasks = real
    return captured


def trial_split(n_trials: int = 12) -> tuple[float, float, float]:
    """(twin CPU, after-twin CPU, biomechanics CPU) per trial, s, over every tenth task of
    the default study (after two warm-up trials: numba compilation is not counted)."""
    import time

    import hipexo.study.runner as runner
    import hipexo.twin.trial as trial

    spent = {"twin": 0.0, "biomech": 0.0}

    def timed(key, fn):
        def call(*args, **kwargs):
            t0 = time.process_time()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[key] += time.process_time() - t0
        return call

    real_run, real_analyse = trial.run_trial, runner.analyse_recordings
    with tempfile.TemporaryDirectory() as tmp:
        tasks = _default_tasks(Path(tmp) / "study")
        sample = tasks[::10][:n_trials]
        for task in tasks[1:3]:
            runner.trial_task(task)
        trial.run_trial = timed("twin", real_run)
        runner.analyse_recordings = timed("biomech", real_analyse)
        try:
            t0 = time.process_time()
            for task in sample:
                runner.trial_task(task)
            total = time.process_time() - t0
        finally:
            trial.run_trial, runner.analyse_recordings = real_run, real_analyse
    n = len(sample)
    return spent["twin"] / n, (total - spent["twin"]) / n, spent["biomech"] / n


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
    twin_s, after_s, biomech_s = trial_split()
    return [
        Result("one trial after the twin (write + biomech), CPU", after_s * 1e3, "ms", twin_s * 1e3,
               "the twin's run_trial CPU (ms)", f"of which biomechanics {biomech_s * 1e3:.1f} ms",
               None),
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
