"""Ctrl-C in `hipexo study` and `hipexo tune`, for real: a subprocess in its own process group
gets SIGINT on the whole group (what a terminal does), after some work is on disk.

Must hold: exit within 2 s, exit code 130, one clean line (no traceback), finished work kept,
and the next run resumes (the finished work is not redone).
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

STOP_WITHIN_S = 2.0


def _start(args: list[str]) -> subprocess.Popen:
    env = dict(os.environ, COLUMNS="200")
    return subprocess.Popen([sys.executable, "-m", "hipexo", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, env=env)


def _wait_for_files(proc: subprocess.Popen, folder: Path, pattern: str, n: int, timeout_s: float):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if len(list(folder.glob(pattern))) >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"finished before the interrupt: {proc.communicate()}")
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    pytest.fail(f"no {n} files {pattern} after {timeout_s} s")


def _interrupt(proc: subprocess.Popen) -> tuple[int, str, str, float]:
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"still running 10 s after Ctrl-C; stderr: {err[-2000:]}")
    return proc.returncode, out, err, time.monotonic() - t0


def _no_survivors(pgid: int) -> bool:
    """No live (non-zombie) process left in the group; zombies wait for the container's init."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return False
    return True


def _interrupt_after(args: list[str], cache, n: int) -> tuple[str, dict]:
    """Start, interrupt once `n` results are cached; check the clean stop; (the one message
    line, {cache file: mtime})."""
    proc = _start(args)
    _wait_for_files(proc, cache, "*.json", n, 120)
    rc, _, err, took = _interrupt(proc)
    assert took < STOP_WITHIN_S, f"took {took:.2f} s to stop"
    assert rc == 130 and "Traceback" not in err and "KeyboardInterrupt" not in err
    line = [x for x in err.splitlines() if "interrupted" in x]
    assert len(line) == 1, err
    time.sleep(0.5)
    assert _no_survivors(proc.pid), "worker processes outlived the interrupt"
    return line[0], {p.name: p.stat().st_mtime_ns for p in cache.glob("*.json")}


def test_study_stops_at_once_keeps_trials_and_resumes(tmp_path):
    out = tmp_path / "study"
    # 4 participants (48 trials): room for two interrupts however fast the trials run
    args = ["study", "--participants", "4", "--time-scale", "0.1", "--out", str(out)]
    line, first = _interrupt_after(args, out / "cache", 2)
    assert len(first) >= 2 and f"{len(first)} of 48 trials are finished" in line
    assert f"to resume, run the same command with --out {out}" in line
    # the rerun takes the finished trials from the cache (they are not rewritten) and runs on
    line, again = _interrupt_after(args, out / "cache", len(first) + 2)
    assert f"({len(first)} from an earlier run)" in line
    assert {k: again[k] for k in first} == first
    assert len(again) >= len(first) + 2


def test_tune_stops_at_once_keeps_points_and_resumes(tmp_path):
    out = tmp_path / "tune"
    args = ["tune", "--duration", "30", "--seeds", "1", "--out", str(out)]
    line, first = _interrupt_after(args, out / "cache", 3)
    assert f"{len(first)} tuning points are finished" in line and f"--out {out}" in line
    # the rerun finishes; the stored points are taken, not simulated again (nor rewritten)
    done = subprocess.run([sys.executable, "-m", "hipexo", *args, "--json"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    again = {p.name: p.stat().st_mtime_ns for p in (out / "cache").glob("*.json")}
    assert {k: again[k] for k in first} == first
    # only the points not on disk were simulated (a setting repeated in the next sweep, its
    # best value, is a cache hit too)
    total = sum(len(s["values"]) for s in summary["sweeps"])
    assert summary["points_run"] == len(again) - len(first)
    assert summary["points_cached"] == total - summary["points_run"] >= len(first)
