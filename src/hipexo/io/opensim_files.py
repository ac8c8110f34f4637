"""OpenSim storage files (.mot, .sto) and marker files (.trc).

A storage file is a header, the line ``endheader``, a line of column labels (the first is
``time``) and one row of numbers per sample, tab-separated (any whitespace is accepted when
reading). Header lines are ``key=value`` (OpenSim Storage and STOFileAdapter: ``version``,
``nRows``, ``nColumns``, ``inDegrees``, ``DataType`` ...) or, in older SIMM-style .mot files,
``key value`` (``datacolumns``, ``datarows``, ``range``, ``name``). A first line without ``=``
is the table's name. ``nRows``/``nColumns`` (or ``datarows``/``datacolumns``), when present,
must agree with the data; anything inconsistent raises `InputError` naming the file.

Example
-------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "q.mot"
>>> _ = write_table(p, ["time", "hip_flexion_r"], np.array([[0.0, 10.0], [0.01, 11.0]]),
...                 in_degrees=True)
>>> read_table(p).column("hip_flexion_r")
array([10., 11.])
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hipexo.config.defaults import MAX_TEXT_FILE_BYTES
from hipexo.errors import InputError
from hipexo.io.paths import input_file

#: Header keys (lower case) that give the number of rows / columns.
_ROW_KEYS = ("nrows", "datarows")
_COL_KEYS = ("ncolumns", "datacolumns")
#: SIMM-style header keys written as ``key value`` (no ``=``).
_SPACE_KEYS = ("name", "datacolumns", "datarows", "range", "version")


@dataclass
class Table:
    """A storage file in memory: `columns[0]` is the time column, `data` is (n_rows, n_columns)."""

    columns: list[str]
    data: np.ndarray
    name: str = ""
    header: dict[str, str] = field(default_factory=dict)
    path: Path | None = None

    @property
    def in_degrees(self) -> bool | None:
        """True / False from the ``inDegrees`` header line, None when the file does not say."""
        value = self.header.get("inDegrees", self.header.get("indegrees"))
        if value is None:
            return None
        return value.strip().lower() in ("yes", "true", "1")

    @property
    def time_s(self) -> np.ndarray:
        return self.data[:, 0]

    def has(self, name: str) -> bool:
        return name in self.columns

    def column(self, name: str) -> np.ndarray:
        """The column `name` as a 1-D array; `InputError` naming the file when it is missing."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            where = self.path or "table"
            raise InputError(f"{where}: no column '{name}'") from None


def _header_pair(line: str, first: bool) -> tuple[str, str] | None:
    if "=" in line:
        key, value = line.split("=", 1)
        return key.strip(), value.strip()
    parts = line.split(None, 1)
    if parts and parts[0].lower() in _SPACE_KEYS:
        return parts[0].lower(), (parts[1].strip() if len(parts) > 1 else "")
    if first:
        return "name", line.strip()
    return None


def _header_int(header: dict[str, str], keys: tuple[str, ...], path: Path) -> int | None:
    for key, value in header.items():
        if key.lower() in keys:
            try:
                return int(value.split()[0])
            except (ValueError, IndexError):
                raise InputError(f"{path}: header line {key}={value} is not an integer") from None
    return None


def read_table(path: Path | str) -> Table:
    """Read an OpenSim .mot/.sto file. Raises `InputError` (one line) when it is malformed."""
    path = input_file(path, "OpenSim table", MAX_TEXT_FILE_BYTES)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc})") from None
    lines = text.splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise InputError(f"{path}: not an OpenSim storage file (no 'endheader' line)") from None
    header: dict[str, str] = {}
    for i, line in enumerate(lines[:end]):
        if line.strip():
            pair = _header_pair(line, first=(i == 0))
            if pair:
                header[pair[0]] = pair[1]
    body_start = end + 1
    while body_start < len(lines) and not lines[body_start].strip():
        body_start += 1
    if body_start >= len(lines):
        raise InputError(f"{path}: no column labels after 'endheader'")
    label_line = lines[body_start]
    columns = label_line.split("\t") if "\t" in label_line else label_line.split()
    columns = [c.strip() for c in columns if c.strip()]
    if not columns or columns[0].lower() != "time":
        raise InputError(f"{path}: the first column must be 'time' (found '{columns[:1]}')")
    if len(set(columns)) != len(columns):
        raise InputError(f"{path}: duplicate column labels")
    rows = [line for line in lines[body_start + 1 :] if line.strip()]
    if not rows:
        raise InputError(f"{path}: no data rows")
    counts = np.fromiter((len(r.split()) for r in rows), dtype=int, count=len(rows))
    bad = np.flatnonzero(counts != len(columns))
    if bad.size:
        r = int(bad[0])
        raise InputError(f"{path}: data row {r + 1} has {counts[r]} values, expected {len(columns)}")
    try:
        # numpy's C text parser (correctly rounded, so 17-digit text reads back bit for bit);
        # pandas costs ~0.4 s of import for a short trial's `hipexo biomech`
        data = np.loadtxt(io.StringIO("\n".join(rows)), dtype=float, ndmin=2, comments=None)
    except ValueError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{path}: malformed data rows ({msg})") from None
    n_rows = _header_int(header, _ROW_KEYS, path)
    if n_rows is not None and n_rows != data.shape[0]:
        raise InputError(f"{path}: header says {n_rows} rows but the file has {data.shape[0]}")
    n_cols = _header_int(header, _COL_KEYS, path)
    if n_cols is not None and n_cols != len(columns):
        raise InputError(f"{path}: header says {n_cols} columns but the file has {len(columns)}")
    return Table(columns=columns, data=data, name=header.get("name", ""), header=header, path=path)


def write_table(
    path: Path | str,
    columns: list[str],
    data: np.ndarray,
    *,
    name: str | None = None,
    in_degrees: bool = False,
    precision: int = 12,
    extra_header: dict[str, str] | None = None,
) -> Path:
    """Write an OpenSim storage file (Storage layout: name, version, nRows, nColumns, inDegrees).

    `columns[0]` must be ``time``; `data` is (n_rows, len(columns)). Numbers are written with
    `precision` significant digits, tab-separated. Returns `path`.
    """
    path = Path(path)
    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(f"data shape {data.shape} does not match {len(columns)} columns")
    if not columns or columns[0] != "time":
        raise ValueError("the first column must be 'time'")
    head = [name or path.stem, "version=1", f"nRows={data.shape[0]}", f"nColumns={len(columns)}",
            f"inDegrees={'yes' if in_degrees else 'no'}"]
    head += [f"{k}={v}" for k, v in (extra_header or {}).items()]
    head += ["endheader", "\t".join(columns)]
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(head) + "\n")
        np.savetxt(f, data, fmt=f"%.{precision}g", delimiter="\t")
    return path


def write_trc(
    path: Path | str,
    t_s: np.ndarray,
    labels: list[str],
    xyz: np.ndarray,
    *,
    units: str = "m",
) -> Path:
    """Write marker trajectories as an OpenSim .trc file (PathFileType 4, X/Y/Z).

    `xyz` is (n_frames, n_markers, 3) in `units` (``m`` or ``mm``); NaN marks a missing marker
    (written as NaN, which OpenSim reads as a gap). Uniform sampling is assumed:
    the data rate is computed from the first and last time.
    """
    path = Path(path)
    t = np.asarray(t_s, dtype=float)
    xyz = np.asarray(xyz, dtype=float)
    if xyz.shape != (len(t), len(labels), 3):
        raise ValueError(f"xyz shape {xyz.shape} does not match ({len(t)}, {len(labels)}, 3)")
    n = len(t)
    rate = (n - 1) / (t[-1] - t[0]) if n > 1 else 1.0
    head = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        f"{rate:.10g}\t{rate:.10g}\t{n}\t{len(labels)}\t{units}\t{rate:.10g}\t1\t{n}",
        "Frame#\tTime\t" + "\t".join(f"{m}\t\t" for m in labels).rstrip("\t"),
        "\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(labels) + 1)),
        "",
    ]
    frames = np.column_stack([np.arange(1, n + 1), t, xyz.reshape(n, -1)])
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(head) + "\n")
        for row in frames:
            cells = [str(int(row[0]))] + ["NaN" if np.isnan(v) else f"{v:.10g}" for v in row[1:]]
            f.write("\t".join(cells) + "\n")
    return path
