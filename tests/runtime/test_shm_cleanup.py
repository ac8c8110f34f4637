"""A run killed with SIGKILL leaves its shared-memory file; the next run removes it."""

import os
import signal
import subprocess
import sys
from pathlib import Path

from hipexo.runtime import shared as M


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_segments_of_dead_processes_are_removed_at_the_next_start():
    folder = Path(M._shared_file_dir())
    dead = folder / f"hipexo-run-{_dead_pid()}-abc123.shm"
    alive = folder / f"hipexo-run-{os.getpid()}-keepme.shm"
    other = folder / "hipexo-run-notapid.shm"  # not named by a process: not ours to judge
    for f in (dead, alive, other):
        f.write_bytes(b"\0" * 64)
    try:
        path, buf = M.create_shared_file(4096)
        buf.close()
        os.unlink(path)
        assert not dead.exists()
        assert alive.exists() and other.exists()
        assert Path(path).name.startswith(f"hipexo-run-{os.getpid()}-")
    finally:
        for f in (dead, alive, other):
            f.unlink(missing_ok=True)


def test_sigkilled_run_leaves_nothing_after_the_next_run(tmp_path):
    """A process that made its segment the way `hipexo run` does and was then SIGKILLed (as a
    run killed in its first second, before the control process unlinked it) leaves the file;
    the next `hipexo run` removes it."""
    code = ("import os, signal; from hipexo.runtime.shared import create_shared_file; "
            "p, _ = create_shared_file(1_500_000); print(p, flush=True); "
            "os.kill(os.getpid(), signal.SIGKILL)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    leaked = Path(proc.stdout.strip())
    assert leaked.exists()
    run = subprocess.run([sys.executable, "-m", "hipexo", "run", "--duration", "0.3", "--no-live",
                          "--json", "--out", str(tmp_path / "b")], capture_output=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert not leaked.exists()
