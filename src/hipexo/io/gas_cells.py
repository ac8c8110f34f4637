"""Cells of a gas-analyser export (xlsx or text grid) to numbers and times: missing-value
markers, decimal commas, clock text (h:mm:ss, mm:ss), Excel time cells and day fractions.
Used by the readers in `hipexo.io.gas`."""

from __future__ import annotations

import datetime as dt
import re

import numpy as np

from hipexo.errors import InputError

_MISSING = {"", "nan", "na", "n/a", "none", "null", "-", "--", "---"}
_CLOCK = re.compile(r"^(\d+):(\d{1,2})(?::(\d{1,2}(?:[.,]\d*)?))?$")
_EXCEL_EPOCH = dt.datetime(1899, 12, 30)


def _name(cell) -> str:
    return " ".join(str(cell).split()).lower() if cell is not None else ""


def _is_blank(cell) -> bool:
    return cell is None or (isinstance(cell, float) and np.isnan(cell)) or _name(cell) in _MISSING


def _number(cell, decimal_comma: bool) -> float | None:
    """float, NaN for a missing cell, None for text that is not a number."""
    if _is_blank(cell):
        return np.nan
    if isinstance(cell, bool | np.bool_):
        return None
    if isinstance(cell, int | float):
        return float(cell)
    s = str(cell).strip()
    if decimal_comma:
        s = s.replace(",", ".")
    try:
        return float(s)
    except ValueError:
        return None


def _clock_s(cell, decimal_comma: bool) -> tuple[float | None, bool]:
    """(seconds, is_day_fraction_candidate) from a Cosmed time cell; None for bad text."""
    if isinstance(cell, dt.datetime):
        return (cell - _EXCEL_EPOCH).total_seconds(), False
    if isinstance(cell, dt.time):
        return cell.hour * 3600 + cell.minute * 60 + cell.second + cell.microsecond / 1e6, False
    if isinstance(cell, dt.timedelta):
        return cell.total_seconds(), False
    if not _is_blank(cell) and isinstance(cell, str):
        m = _CLOCK.match(cell.strip())
        if m:
            a, b, c = m.groups()
            if c is None:  # mm:ss
                return int(a) * 60 + int(b), False
            return int(a) * 3600 + int(b) * 60 + float(c.replace(",", ".")), False
    value = _number(cell, decimal_comma)
    return value, value is not None and not np.isnan(value)


def _column(rows, col, src, label, line_no, decimal_comma) -> np.ndarray:
    cells = [row[col] if col < len(row) else None for row in rows]
    if not decimal_comma and not any(isinstance(c, bool) for c in cells):
        try:  # fast path: every cell already a number (None -> NaN)
            return np.array(cells, dtype=float)
        except (TypeError, ValueError):
            pass  # text somewhere: parse cell by cell to name it
    out = np.full(len(rows), np.nan)
    for k, row in enumerate(rows):
        cell = row[col] if col < len(row) else None
        value = _number(cell, decimal_comma)
        if value is None:
            raise InputError(
                f"{src}: text {str(cell).strip()!r} in numeric column {label} at row {line_no[k]}"
            )
        out[k] = value
    return out
