"""Choosing the best point of a sweep by balancing the three tracking metrics.

The paper chose the spring that "struck the best balance between the different error metrics"
and the gains that minimised the errors (Mohammadzadeh Gonabadi et al., §3.1) without giving a
formula. hipexo makes the balance explicit *(choice)*: each metric is scaled to [0, 1] over
the sweep (0 = best point of the sweep, 1 = worst), the scaled metrics are averaged with
weights (default: within-stride RMSE 1/2, between-stride RMSE 1/4, oscillation level 1/4, since
within-stride RMSE is the paper's headline metric), and the point with the lowest score wins.
Ties go to the first point; for the Ki and Kd sweeps the first point (0) is also kept unless
another lowers the within-stride RMSE by a clear margin, so that a gain without a clear effect
stays at zero, as the paper decided for Kd.
"""

from __future__ import annotations

import numpy as np

METRICS = ("within_stride_rmse_nm", "between_stride_rmse_nm", "oscillation_level")
DEFAULT_WEIGHTS = {
    "within_stride_rmse_nm": 0.5,
    "between_stride_rmse_nm": 0.25,
    "oscillation_level": 0.25,
}


def balanced_scores(
    metrics: dict[str, np.ndarray], weights: dict[str, float] | None = None
) -> np.ndarray:
    """Weighted mean of min-max scaled metrics per sweep point (lower is better).

    Parameters
    ----------
    metrics : metric name -> (n_points,) values, lower is better.
    weights : metric name -> weight; normalised to sum 1. Defaults to `DEFAULT_WEIGHTS`.

    Examples
    --------
    >>> balanced_scores({"a": np.array([1.0, 2.0, 3.0]), "b": np.array([3.0, 1.0, 2.0])},
    ...                 {"a": 1.0, "b": 1.0})
    array([0.5 , 0.25, 0.75])
    """
    weights = dict(DEFAULT_WEIGHTS if weights is None else weights)
    total = sum(weights.values())
    if total <= 0:
        raise ValueError("weights must sum to a positive number")
    score = None
    for name, w in weights.items():
        x = np.asarray(metrics[name], dtype=float)
        span = np.nanmax(x) - np.nanmin(x)
        # A metric that does not vary over the sweep carries no information for the choice.
        scaled = np.zeros_like(x) if span <= 0 else (x - np.nanmin(x)) / span
        scaled = np.where(np.isfinite(scaled), scaled, 1.0)
        score = w / total * scaled if score is None else score + w / total * scaled
    return score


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
