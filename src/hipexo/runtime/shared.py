"""The memory a control process and its supervisor share, and the layout both agree on.

One block of bytes (a file in /dev/shm mapped by both processes, or a bytearray when the
session runs in a thread) holds three parts, in this order:

1. control words (float64): the supervisor's command (GO, RAMP, STOP), the session's state and
   stop reason, whether the data are simulated, device silence and packet counters;
2. the ring of log rows (`hipexo.runtime.ringlog.Ring`), columns `LOG_SIGNALS`;
3. the loop's timing record (`hipexo.runtime.loop.TickRecord`).

No lock is needed: the command word only ever rises (either side may raise it, e.g. on a
signal), every other word has the control process as its only writer.
"""

from __future__ import annotations

import mmap
import os

import numpy as np

from hipexo.control import state as S
from hipexo.runtime.loop import TickRecord
from hipexo.runtime.ringlog import Ring

#: Log columns of a run, in ring order: the controller's per-leg outputs (right then left, in
#: the order of its `out` array, so one slice copies them), the sensor values, then the rest
#: of what the controller read (its clock `device_t_s`, load-cell sample id, remote stop,
#: heartbeat time), so that a log replays the control law exactly. Every standard signal of
#: `hipexo.runtime.logfile` is among them.
LOG_SIGNALS = (
    [f"{name}_{leg}" for leg in "rl" for name in S.OUT_SIGNALS]
    + [f"{base}_{leg}" for base in ("measured_force_n", "grf_vertical_n", "hip_angle_rad")
       for leg in "rl"]
    + ["t_s", "device_t_s", "sample_id", "remote_stop", "heartbeat_t_s"]
)  # fmt: skip
_N_OUT2 = 2 * S.N_OUT
_T, _DEV_T, _SID, _RS, _HB = range(_N_OUT2 + 6, _N_OUT2 + 11)

# control words (float64 slots of the shared block)
C_COMMAND, C_STATE, C_REASON, C_SIMULATED, C_SILENT_S = 0, 1, 2, 3, 4
C_UDP = 8  # device counters, see UDP_COUNTERS
N_CONTROL = 24
UDP_COUNTERS = ("frames", "lost", "out_of_order", "corrupt", "foreign", "clamped", "envelope_zeroed")
GO, RAMP, STOP = 1, 2, 3  # commands (0 = wait)
STARTING, READY, RUNNING, DONE, FAILED = 0, 1, 2, 3, 4  # states
REASONS = {0: "", 1: "duration", 2: "interrupted", 3: "device-lost", 4: "supervisor-lost"}
R_DURATION, R_INTERRUPTED, R_DEVICE_LOST, R_SUPERVISOR_LOST = 1, 2, 3, 4


class SharedBlock:
    """The memory shared by the control process and its supervisor: control words, the ring
    of log rows, the loop's timing record. `buffer` = any writable buffer of `nbytes(...)`
    bytes (a shared file mapping between processes, a bytearray within one)."""

    def __init__(self, ring_rows: int, record_ticks: int, period_s: float, buffer=None) -> None:
        ring_bytes = Ring.nbytes(len(LOG_SIGNALS), ring_rows)
        if buffer is None:
            buffer = bytearray(self.nbytes(ring_rows, record_ticks))
        self.buffer = buffer
        mv = memoryview(buffer).cast("B")
        self.control = np.ndarray((N_CONTROL,), dtype=np.float64, buffer=mv[: 8 * N_CONTROL])
        off = 8 * N_CONTROL
        self.ring = Ring(len(LOG_SIGNALS), ring_rows, mv[off : off + ring_bytes])
        off += ring_bytes
        self.record = TickRecord(record_ticks, period_s, mv[off:])

    @staticmethod
    def nbytes(ring_rows: int, record_ticks: int) -> int:
        return (
            8 * N_CONTROL
            + Ring.nbytes(len(LOG_SIGNALS), ring_rows)
            + TickRecord.nbytes(record_ticks)
        )

    def request(self, command: int) -> None:
        """GO, RAMP or STOP (a request never goes back to a milder one)."""
        self.control[C_COMMAND] = max(self.control[C_COMMAND], command)


def _shared_file_dir() -> str:
    """RAM-backed folder for the shared block where there is one (Linux /dev/shm)."""
    import tempfile

    return "/dev/shm" if os.path.isdir("/dev/shm") else tempfile.gettempdir()


#: Shared files are named ``hipexo-run-<pid of the creating process>-<random>.shm``.
SHARED_PREFIX = "hipexo-run-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive, not ours
        return True
    return True


def remove_stale_shared_files(folder: str | None = None) -> list[str]:
    """Remove shared files whose creating process is gone (a run killed with SIGKILL before its
    control process unlinked the file leaves it behind). Returns the removed paths."""
    import re

    folder = folder or _shared_file_dir()
    pattern = re.compile(rf"^{SHARED_PREFIX}(\d+)-[^/]+\.shm$")
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = pattern.match(name)
        if m and not _alive(int(m.group(1))):
            path = os.path.join(folder, name)
            try:
                os.unlink(path)
                removed.append(path)
            except OSError:  # removed meanwhile, or not ours
                pass
    return removed


def create_shared_file(nbytes: int) -> tuple[str, mmap.mmap]:
    """A new zero-filled file of `nbytes` bytes, mapped; (path, map). Stale files of dead
    runs are removed first."""
    import tempfile

    remove_stale_shared_files()
    fd, path = tempfile.mkstemp(prefix=f"{SHARED_PREFIX}{os.getpid()}-", suffix=".shm",
                                dir=_shared_file_dir())
    try:
        os.ftruncate(fd, nbytes)
        return path, mmap.mmap(fd, nbytes)
    finally:
        os.close(fd)
