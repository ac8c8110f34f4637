"""Stride segmentation and time normalisation.

A stride runs from one ipsilateral heel strike to the next. Strides are resampled to a fixed
number of points (101 by default: 0, 1, ..., 100 % of the stride) by linear interpolation.
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import STRIDE_POINTS
from hipexo.errors import InputError


def stride_bounds(heel_strikes_s: np.ndarray) -> np.ndarray:
    """(n_strides, 2) array of [start_s, end_s] from consecutive heel strikes, s."""
    hs = np.asarray(heel_strikes_s, dtype=float)
    if hs.ndim != 1:
        raise InputError("heel strikes must be a 1-D array of times")
    if np.any(np.diff(hs) <= 0):
        raise InputError("heel strike times must be strictly increasing")
    return np.column_stack([hs[:-1], hs[1:]])


def time_normalise(
    t_s: np.ndarray,
    signal: np.ndarray,
    heel_strikes_s: np.ndarray,
    n_points: int = STRIDE_POINTS,
) -> np.ndarray:
    """Cut `signal` into strides and resample each to `n_points` samples.

    Parameters
    ----------
    t_s : (n,) strictly increasing sample times, s.
    signal : (n,) or (n, k) samples at `t_s`.
    heel_strikes_s : (m,) heel-strike times, s; strides lying outside `t_s` are dropped.
    n_points : points per stride, both ends included (101 gives 1 % steps).

    Returns
    -------
    (n_strides, n_points) or (n_strides, n_points, k) array.

    Examples
    --------
    >>> t = np.linspace(0, 2, 2001)
    >>> time_normalise(t, t, [0.0, 1.0, 2.0], n_points=3)
    array([[0. , 0.5, 1. ],
           [1. , 1.5, 2. ]])
    """
    t = np.asarray(t_s, dtype=float)
    x = np.asarray(signal, dtype=float)
    if x.shape[0] != t.shape[0]:
        raise InputError(f"signal has {x.shape[0]} samples but time has {t.shape[0]}")
    bounds = stride_bounds(heel_strikes_s)
    if len(t) < 2:
        raise InputError("need at least two samples to normalise strides")
    inside = (bounds[:, 0] >= t[0]) & (bounds[:, 1] <= t[-1])
    bounds = bounds[inside]
    frac = np.linspace(0.0, 1.0, n_points)
    targets = bounds[:, :1] + (bounds[:, 1:] - bounds[:, :1]) * frac  # (n_strides, n_points)
    if x.ndim == 1:
        return np.interp(targets.ravel(), t, x).reshape(targets.shape)
    cols = [np.interp(targets.ravel(), t, x[:, j]).reshape(targets.shape) for j in range(x.shape[1])]
    return np.stack(cols, axis=-1)
