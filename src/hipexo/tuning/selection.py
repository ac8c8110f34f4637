"""Choosing the best point of a sweep by balancing the three tracking metrics.

The paper chose the spring that "struck the best balance between the different error metrics"
and the gains that minimised the errors (Mohammadzadeh Gonabadi et al., §3.1) without giving a
formula. hipexo makes the balance explicit *(choice)*: a min-max score on a common scale.

- The three metrics are error amplitudes: the two RMSEs in Nm and the oscillation level, an
  energy (Nm^2 s), through its square root (about its RMS in Nm x sqrt(stride time)).
- Each metric's excess over its best point in the sweep is divided by ONE range, the largest
  of the three metrics' ranges over the sweep (0 = best point of that metric, 1 = the worst
  point of the metric that varies most), then weighted (default: within-stride RMSE 1/2,
  between-stride RMSE 1/4, oscillation 1/4, since within-stride RMSE is the paper's headline
  metric) and summed; the point with the lowest score wins.

Scaling each metric by its own range instead would let a metric that barely matters decide:
on the twin the between-stride RMSE rises from 0.027 to 0.048 Nm across Kp 10-110 while the
within-stride RMSE falls from 3.1 to 0.7 Nm, and per-metric scaling then prefers Kp 50 (within
1.17 Nm) to Kp 95 (0.71 Nm). On the common scale a stiff spring's oscillation (amplitude of
0.3 Nm and more) still counts fully.

Ties go to the first point; for the Ki and Kd sweeps the first point (0) is also kept unless
another lowers the within-stride RMSE by a clear margin, so that a gain without a clear effect
stays at zero, as the paper decided for Kd.
"""

from __future__ import annotations

import numpy as np

METRICS = ("within_stride_rmse_nm", "between_stride_rmse_nm", "oscillation_level")
#: Metrics that are energies (squared amplitudes): compared through their square roots.
ENERGY_METRICS = ("oscillation_level",)
DEFAULT_WEIGHTS = {
    "within_stride_rmse_nm": 0.5,
    "between_stride_rmse_nm": 0.25,
    "oscillation_level": 0.25,
}


def balanced_scores(
    metrics: dict[str, np.ndarray], weights: dict[str, float] | None = None
) -> np.ndarray:
    """Weighted sum of each metric's excess over its best, on one common scale (lower is better).

    Parameters
    ----------
    metrics : metric name -> (n_points,) values, lower is better; names in `ENERGY_METRICS`
        are energies and enter through their square roots.
    weights : metric name -> weight; normalised to sum 1. Defaults to `DEFAULT_WEIGHTS`.

    A metric's non-finite values count as its worst possible, the full common range.

    Examples
    --------
    >>> balanced_scores({"a": np.array([1.0, 2.0, 3.0]), "b": np.array([3.0, 1.0, 2.0])},
    ...                 {"a": 1.0, "b": 1.0})
    array([0.5 , 0.25, 0.75])
    >>> balanced_scores({"a": np.array([1.0, 3.0]), "b": np.array([0.2, 0.1])}, {"a": 1.0, "b": 1.0})
    array([0.025, 0.5  ])
    """
    weights = dict(DEFAULT_WEIGHTS if weights is None else weights)
    total = sum(weights.values())
    if total <= 0:
        raise ValueError("weights must sum to a positive number")
    amplitude = {}
    for name in weights:
        x = np.asarray(metrics[name], dtype=float)
        amplitude[name] = np.sqrt(np.maximum(x, 0.0)) if name in ENERGY_METRICS else x
    finite = [x[np.isfinite(x)] for x in amplitude.values()]
    scale = max((np.ptp(x) for x in finite if x.size), default=0.0)
    score = 0.0
    for name, w in weights.items():
        x = amplitude[name]
        ok = np.isfinite(x)
        if scale <= 0 or not ok.any():  # nothing varies: no information for the choice
            excess = np.where(ok, 0.0, 1.0)
        else:
            excess = np.where(ok, (x - np.min(x[ok])) / scale, 1.0)
        score = score + w / total * excess
    return np.asarray(score, dtype=float) * np.ones(len(next(iter(amplitude.values()))))


def best_index(
    metrics: dict[str, np.ndarray],
    weights: dict[str, float] | None = None,
    keep_first_within: float = 0.0,
) -> int:
    """Index of the best-balanced sweep point.

    With `keep_first_within` > 0, the first point (the simplest setting, e.g. Ki = 0) is kept
    unless the best-balanced point lowers the within-stride RMSE by more than that fraction.
    """
    score = balanced_scores(metrics, weights)
    i = int(np.argmin(score))
    within = np.asarray(metrics["within_stride_rmse_nm"], dtype=float)
    if keep_first_within > 0 and within[i] >= within[0] * (1.0 - keep_first_within):
        return 0
    return i
