"""Running a command as a subprocess: wall time, user+sys CPU of the whole process tree and its
peak total resident memory (sampled), for the start-up and cohort benchmarks."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

BIN = Path(sys.executable).parent


@dataclass
class Run:
    wall_s: float
    cpu_s: float  # user + sys of the command and every child it waited for
    peak_rss_mb: float  # largest sum over the process tree of the resident set sizes
    returncode: int
    stdout: str


def run_command(argv: list[str], sample_s: float = 0.1) -> Run:
    import psutil

    before = os.times()
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    peak = [0]
    done = threading.Event()

    def sample() -> None:
        try:
            root = psutil.Process(proc.pid)
        except psutil.NoSuchProcess:
            return
        while not done.is_set():
            total = 0
            try:
                for p in [root, *root.children(recursive=True)]:
                    try:
                        total += p.memory_info().rss
                    except psutil.NoSuchProcess:
                        pass
            except psutil.NoSuchProcess:
                break
            peak[0] = max(peak[0], total)
            done.wait(sample_s)

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    stdout, _ = proc.communicate()
    wall = time.perf_counter() - t0
    done.set()
    thread.join()
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return Run(wall, cpu, peak[0] / 1e6, proc.returncode, stdout)


def best_of(argv: list[str], n: int = 5) -> Run:
    """The fastest of `n` runs (start-up times: the least disturbed by other load)."""
    runs = [run_command(argv, sample_s=1.0) for _ in range(n)]
    return min(runs, key=lambda r: r.wall_s)


def folder_mb(path: Path) -> float:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file()) / 1e6
