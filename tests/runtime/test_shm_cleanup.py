"""A run killed with SIGKILL leaves its shared-memory file; the next run removes it."""

import os
import signal
import subprocess
import sys
import time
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
    folder = Path(M._shared_file_dir())
    leaked = []
    for attempt in range(5):  # the control process unlinks the file once mapped: kill before
        proc = subprocess.Popen([sys.executable, "-m", "hipexo", "run", "--duration", "30",
                                 "--no-live", "--json", "--out", str(tmp_path / f"a{attempt}")],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline, mine = time.monotonic() + 60, []
        while time.monotonic() < deadline and not mine and proc.poll() is None:
            mine = list(folder.glob(f"hipexo-run-{proc.pid}-*.shm"))
            time.sleep(0.002)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        time.sleep(0.5)
        leaked = [f for f in mine if f.exists()]
        if leaked:
            break
    assert leaked, "could not kill a run before its control process unlinked the file"
    code = subprocess.run([sys.executable, "-m", "hipexo", "run", "--duration", "0.3", "--no-live",
                           "--json", "--out", str(tmp_path / "b")], capture_output=True, timeout=120)
    assert code.returncode == 0, code.stderr
    assert not any(f.exists() for f in leaked)
