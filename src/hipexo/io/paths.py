"""The one check of every path a reader opens and of every output folder a command writes.

A reader only ever opens a regular file of bounded size: a directory, a FIFO, a device (a
symlink to /dev/zero), a socket or a file larger than the reader's bound is refused with a
one-line `InputError` before anything reads it (a FIFO blocks forever, /dev/zero never ends, a
directory named ``*.c3d`` spins inside the C3D library). An output folder must be a folder
that exists or can be created, and be writable; `check_output_dir` says so without creating
it, so a command can refuse a bad ``--out`` before it computes anything.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from hipexo.config.defaults import MAX_INPUT_FILE_BYTES
from hipexo.errors import InputError


def _size(n: float) -> str:
    for unit in ("bytes", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000.0
    return f"{n:.1f} TB"  # pragma: no cover


def input_file(path: Path | str, what: str = "file", max_bytes: int = MAX_INPUT_FILE_BYTES) -> Path:
    """`path` when it is a readable regular file of at most `max_bytes` (symlinks followed).

    `what` names the file in the message ("GRF file", "config file" ...).
    """
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"{p}: no such file (the {what})") from None
    except (OSError, ValueError) as exc:  # ELOOP, ENAMETOOLONG, NUL in the name ...
        raise InputError(f"{p}: cannot open the {what} ({getattr(exc, 'strerror', None) or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{p}: is a directory, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "a device")
        raise InputError(f"{p}: is {kind}, not a regular file (the {what} must be a file)")
    if st.st_size > max_bytes:
        raise InputError(f"{p}: {_size(st.st_size)}, larger than the {_size(max_bytes)} a {what} "
                         f"may have")
    if not os.access(p, os.R_OK):
        raise InputError(f"{p}: permission denied (cannot read the {what})")
    return p


def check_output_dir(path: Path | str, flag: str = "--out") -> Path:
    """`path` when it is a writable folder or could be created as one; nothing is created."""
    p = Path(path)
    probe = p
    while True:
        try:
            st = probe.stat()
        except FileNotFoundError:
            parent = probe.parent
            if parent == probe:
                break
            probe = parent
            continue
        except (OSError, ValueError) as exc:
            raise InputError(f"{flag} {p}: unusable path ({getattr(exc, 'strerror', None) or exc})") from None
        if not stat.S_ISDIR(st.st_mode):
            where = "exists and is not a folder" if probe == p else f"lies under {probe}, which is not a folder"
            raise InputError(f"{flag} {p}: {where}")
        if not os.access(probe, os.W_OK | os.X_OK):
            raise InputError(f"{flag} {p}: cannot write in {probe} (permission denied)")
        break
    return p


def output_dir(path: Path | str, flag: str = "--out") -> Path:
    """Create (with parents) and return the output folder `path`; `InputError` when it cannot be."""
    p = check_output_dir(path, flag)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{flag} {p}: cannot create the folder ({exc.strerror or exc})") from None
    return p
