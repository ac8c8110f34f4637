"""Foot contact events from the vertical ground reaction force of one belt / plate.

A heel strike is the vertical GRF rising through `threshold_n` (20 N by default, a common
force-plate contact threshold); a toe-off is it falling through the threshold. Contact or
swing phases shorter than `min_phase_s` are treated as noise and merged away (a short dip
during stance or a short spike during swing does not make an event). By default an event is the
time of the first sample on the new side of the threshold (the detection is exact to within one
sample); ``interpolate=True`` places it at the linear-interpolated crossing between two samples.

Example
-------
>>> t = np.arange(0, 3, 0.001)
>>> fz = np.where((t % 1.0) < 0.6, 700.0, 0.0)     # stance 0-0.6 s of each second
>>> heel_strikes(t, fz)
array([1., 2.])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hipexo.config.defaults import EVENT_MIN_PHASE_S, GRF_CONTACT_N
from hipexo.errors import InputError


@dataclass(frozen=True)
class ContactEvents:
    heel_strikes_s: np.ndarray
    toe_offs_s: np.ndarray


def _drop_short(idx: np.ndarray, kind: np.ndarray, t: np.ndarray, start_kind: int, min_s: float):
    """Drop pairs (event of `start_kind`, next event) closer than `min_s`; kinds alternate."""
    if len(idx) < 2:
        return idx, kind
    dur = t[idx[1:]] - t[idx[:-1]]
    pair = (kind[:-1] == start_kind) & (dur < min_s)
    drop = np.zeros(len(idx), dtype=bool)
    drop[:-1] |= pair
    drop[1:] |= pair
    return idx[~drop], kind[~drop]


def contact_events(
    t_s: np.ndarray,
    fz_n: np.ndarray,
    threshold_n: float = GRF_CONTACT_N,
    *,
    min_phase_s: float = EVENT_MIN_PHASE_S,
    interpolate: bool = False,
) -> ContactEvents:
    """Heel strikes and toe-offs (s) of one leg from its vertical GRF (N), vectorised.

    Parameters
    ----------
    t_s : (n,) increasing sample times, s.
    fz_n : (n,) vertical GRF of the leg, N (positive upward).
    threshold_n : contact threshold, N.
    min_phase_s : shortest contact or swing phase accepted, s.
    interpolate : place events between samples by linear interpolation.
    """
    t = np.asarray(t_s, dtype=float)
    f = np.asarray(fz_n, dtype=float)
    if t.shape != f.shape or t.ndim != 1:
        raise InputError(f"time ({t.shape}) and vertical force ({f.shape}) must be 1-D and equally long")
    if not np.isfinite(f).all():
        raise InputError("vertical force holds NaN or infinite values")
    on = f >= threshold_n
    change = np.flatnonzero(on[1:] != on[:-1]) + 1  # first sample of the new state
    kind = np.where(on[change], 1, -1)  # +1 rise (heel strike), -1 fall (toe-off)
    # Merge short swings first (chatter at a heel strike), then drop short contacts (spikes).
    change, kind = _drop_short(change, kind, t, -1, min_phase_s)
    change, kind = _drop_short(change, kind, t, 1, min_phase_s)
    if interpolate:
        i = change
        frac = (threshold_n - f[i - 1]) / (f[i] - f[i - 1])
        times = t[i - 1] + frac * (t[i] - t[i - 1])
    else:
        times = t[change]
    return ContactEvents(heel_strikes_s=times[kind == 1], toe_offs_s=times[kind == -1])


def heel_strikes(
    t_s: np.ndarray,
    fz_n: np.ndarray,
    threshold_n: float = GRF_CONTACT_N,
    *,
    min_phase_s: float = EVENT_MIN_PHASE_S,
    interpolate: bool = False,
) -> np.ndarray:
    """Heel-strike times, s (see `contact_events`; its `toe_offs_s` are the toe-offs)."""
    return contact_events(t_s, fz_n, threshold_n, min_phase_s=min_phase_s, interpolate=interpolate).heel_strikes_s
