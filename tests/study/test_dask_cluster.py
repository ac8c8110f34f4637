"""The study on real Dask clusters: worker processes (pickling, imports, numba in each), a
cluster started from the command line, and a worker SIGKILLed mid-study. Tables must equal
those of the local run (tests/study/conftest.py)."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from study_tables import SMALL, assert_same_tables

from hipexo.study.runner import StudyOptions, run_study

BIN = Path(sys.executable).parent
N_TRIALS = 24


def _warm_seconds(address: str) -> dict:
    from dask.distributed import Client

    with Client(address, timeout="20s") as c:
        return c.run(lambda dask_worker: getattr(dask_worker, "hipexo_warm_s", None))


def test_multi_process_local_cluster_gives_the_local_tables(reference_study, tmp_path):
    from dask.distributed import LocalCluster

    ref, _ = reference_study
    out = tmp_path / "lc"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        s = run_study(out, StudyOptions(**SMALL, scheduler=cluster.scheduler_address,
                                        progress=False))
        warm = _warm_seconds(cluster.scheduler_address)
    assert s["timing"]["workers"] == "dask" and s["timing"]["trials_run"] == N_TRIALS
    # each worker process compiled/loaded the twin once, in the plugin, before its tasks
    assert len(warm) == 2 and all(v is not None and v > 0 for v in warm.values())
    assert_same_tables(ref, out)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(cond, timeout_s: float, what: str) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


@pytest.fixture
def cli_cluster(tmp_path):
    """`dask scheduler` and two `dask worker` processes (no nanny) on 127.0.0.1."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    log = (tmp_path / "cluster.log").open("w")
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                               str(port), "--no-dashboard"], stdout=log, stderr=log, env=env)]
    try:
        _wait(lambda: _connects(port), 60, "the scheduler")
        for i in range(2):
            procs.append(subprocess.Popen(
                [str(BIN / "dask"), "worker", address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard", "--name", f"w{i}", "--memory-limit", "0"],
                stdout=log, stderr=log, env=env))
        from dask.distributed import Client

        with Client(address, timeout="20s") as c:
            c.wait_for_workers(2, timeout=90)
        yield address, procs[1:]
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


def _connects(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return True
    except OSError:
        return False


def test_cli_cluster_survives_a_worker_killed_mid_study(reference_study, cli_cluster, tmp_path):
    ref, _ = reference_study
    address, workers = cli_cluster
    out = tmp_path / "killed"
    study = subprocess.Popen(
        [str(BIN / "hipexo"), "study", "--participants", "2", "--time-scale", "0.1",
         "--scheduler", address, "--out", str(out), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    cache = out / "cache"
    _wait(lambda: len(list(cache.glob("*.json"))) >= 2 or study.poll() is not None, 180,
          "the first trials")
    done_at_kill = len(list(cache.glob("*.json")))
    os.kill(workers[0].pid, signal.SIGKILL)
    stdout, stderr = study.communicate(timeout=300)
    assert study.returncode == 0, stderr[-2000:]
    assert workers[0].wait(timeout=10) == -signal.SIGKILL
    assert done_at_kill < N_TRIALS, "the study finished before the kill: the test proved nothing"
    s = json.loads(stdout)
    assert s["timing"]["trials_run"] == N_TRIALS
    assert len(list(cache.glob("*.json"))) == N_TRIALS
    assert_same_tables(ref, out)


def test_optimizer_cohort_benchmark_on_the_cli_cluster_equals_the_local_run(cli_cluster, tmp_path):
    """`hipexo optimize --cohort ... --scheduler`: every run pickled to the `dask worker`
    processes and back; its runs and summary equal the local process pool's."""
    import pandas as pd

    address, _ = cli_cluster
    base = [str(BIN / "hipexo"), "optimize", "--cohort", "2", "--seeds", "1", "--optimizer",
            "cma,random", "--budget-min", "6", "--json"]
    local = subprocess.run(base + ["--out", str(tmp_path / "local")], capture_output=True,
                           text=True, timeout=600)
    dask = subprocess.run(base + ["--scheduler", address, "--out", str(tmp_path / "dask")],
                          capture_output=True, text=True, timeout=600)
    assert local.returncode == 0, local.stderr[-2000:]
    assert dask.returncode == 0, dask.stderr[-2000:]
    a, b = json.loads(local.stdout), json.loads(dask.stdout)
    assert a["optimizers"] == b["optimizers"] and set(a["optimizers"]) == {"cma", "random"}
    runs_a = pd.read_csv(tmp_path / "local" / "benchmark_runs.csv", comment="#")
    runs_b = pd.read_csv(tmp_path / "dask" / "benchmark_runs.csv", comment="#")
    assert len(runs_a) == 4
    # every column but the runs' own wall time, exactly
    pd.testing.assert_frame_equal(runs_a.drop(columns="wall_s"), runs_b.drop(columns="wall_s"),
                                  check_exact=True)
