"""Stride segmentation and time normalisation.

A stride runs from one ipsilateral heel strike to the next. Strides are resampled to a fixed
number of points (101 by default: 0, 1, ..., 100 % of the stride) by linear interpolation.

Outlier strides (`outlier_strides`): at each stride % the band median +- 1.5 IQR is computed
across strides; a stride is an outlier when its curve lies outside the band at more than
`max_outside_fraction` of its samples (default 0.30). The band rule is the paper's (§2.4,
after its ref. [41]); the fraction is a hipexo choice: under smooth Gaussian stride-to-stride
variability about 3-4 % of normal strides exceed 30 % (the band is +-2.0 SD, and a stride that
is off is off over long stretches), while a stride corrupted over its stance phase (a stumble,
a foot on the wrong belt) is outside for 60 % or more of it.
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import OUTLIER_IQR_FACTOR, OUTLIER_MAX_OUTSIDE_FRACTION, STRIDE_POINTS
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


def outside_band_fraction(curves: np.ndarray, iqr_factor: float = OUTLIER_IQR_FACTOR) -> np.ndarray:
    """Per stride, the fraction of samples outside median +- `iqr_factor` IQR (across strides).

    curves : (n_strides, n_points) or (n_strides, n_points, k); with k channels the fraction is
    per channel, shape (n_strides, k). The band is never narrower than +-0.1 % of the median
    curve's range, so that strides equal up to rounding (identical synthetic strides, zero
    force in swing) are inside it; with measured strides the IQR is far wider than that.
    """
    x = np.asarray(curves, dtype=float)
    if x.ndim not in (2, 3):
        raise InputError(f"stride curves must be (strides, points[, channels]), got shape {x.shape}")
    if not np.isfinite(x).all():
        raise InputError("stride curves hold NaN or infinite values")
    q1, med, q3 = np.percentile(x, [25.0, 50.0, 75.0], axis=0)
    half_width = np.maximum(iqr_factor * (q3 - q1), 1e-3 * np.ptp(med, axis=0))
    outside = np.abs(x - med) > half_width
    return outside.mean(axis=1)


def outlier_strides(
    curves: np.ndarray | list[np.ndarray],
    *,
    iqr_factor: float = OUTLIER_IQR_FACTOR,
    max_outside_fraction: float = OUTLIER_MAX_OUTSIDE_FRACTION,
    min_strides: int = 4,
) -> np.ndarray:
    """Boolean mask, True for outlier strides (see the module docstring).

    curves : one array (n_strides, n_points[, k]) or a list of them (several signals of the same
    strides, e.g. vertical GRF, limb power and hip moment): a stride is an outlier when it is
    one in any signal or channel. With fewer than `min_strides` strides the quartiles mean
    little and no stride is removed.

    Examples
    --------
    >>> base = np.sin(np.linspace(0, 2 * np.pi, 101))
    >>> curves = np.array([base * (1 + 0.01 * k) for k in range(10)] + [base + 1.0])
    >>> np.flatnonzero(outlier_strides(curves))
    array([10])
    """
    signals = [curves] if isinstance(curves, np.ndarray) else list(curves)
    if not signals:
        raise InputError("no stride curves given")
    n = {np.asarray(s).shape[0] for s in signals}
    if len(n) != 1:
        raise InputError(f"stride curve sets have different numbers of strides {sorted(n)}")
    n_strides = n.pop()
    mask = np.zeros(n_strides, dtype=bool)
    if n_strides < min_strides:
        return mask
    for s in signals:
        frac = outside_band_fraction(s, iqr_factor)
        frac = frac if frac.ndim == 1 else frac.max(axis=1)
        mask |= frac > max_outside_fraction
    return mask
