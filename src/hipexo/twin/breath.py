"""Breath-by-breath gas exchange of a virtual participant (always labelled simulated).

The participant follows a schedule of segments (start_s, end_s, metabolic power W). Its true
metabolic power follows first-order kinetics towards each segment's level (tau 42 s,
Selinger & Donelan 2014): P(t) = L_k + (P(s_k) - L_k) exp(-(t - s_k)/tau) inside segment k,
continuous across segment boundaries. Between segments (a gap) the last level is held.

Breaths arrive at log-normal intervals (mean 3 s, CV 20 %). Each breath's power is
P(t) x drift(t) x (1 + e), with e white noise (SD 10 %) and drift a slow Ornstein-Uhlenbeck
process (SD 2 %, correlation time 300 s). Power is turned into gas rates at RER 0.85 by
inverting Brockway's equation, VO2 = P / (16.58 + 4.51 RER), VCO2 = RER VO2, with a small
independent VCO2 noise (SD 3 %) so the per-breath RER scatters like a real one. With the
Brockway equation the estimator therefore sees exactly the simulated power.

Example
-------
>>> df = simulate_breaths([(0, 300, 120.0), (300, 420, 280.0)], body_mass_kg=65.3, seed=1)
>>> list(df.columns)
['time_s', 'vo2_ml_per_min', 'vco2_ml_per_min']
>>> df.attrs["simulated"]
True
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from hipexo.config.defaults import (
    BREATH_DRIFT_CV,
    BREATH_DRIFT_TAU_S,
    BREATH_FAST_FRACTION,
    BREATH_FAST_TAU_S,
    BREATH_INTERVAL_CV,
    BREATH_INTERVAL_S,
    BREATH_NOISE_CV,
    BREATH_RER_NOISE_CV,
    BREATH_TAU_CV,
    BREATH_TAU_MEDIAN_RATIO,
    BROCKWAY_VCO2,
    BROCKWAY_VO2,
    METABOLIC_TAU_S,
    SIMULATED_LABEL,
    SIMULATED_RER,
)
from hipexo.errors import InputError

Segment = tuple[float, float, float]


def _check_segments(segments: Sequence[Segment]) -> np.ndarray:
    seg = np.asarray(segments, dtype=float)
    if seg.ndim != 2 or seg.shape[1] != 3 or seg.shape[0] == 0:
        raise InputError("segments must be a non-empty list of (start_s, end_s, power_w)")
    if not np.all(np.isfinite(seg)):
        raise InputError("segments must be finite numbers")
    if np.any(seg[:, 1] <= seg[:, 0]):
        raise InputError("each segment must end after it starts")
    if np.any(seg[1:, 0] < seg[:-1, 1] - 1e-9):
        raise InputError("segments must be in time order and must not overlap")
    if np.any(seg[:, 2] <= 0):
        raise InputError("segment metabolic power must be positive (W)")
    return seg


def model_power_w(
    segments: Sequence[Segment],
    t_s: np.ndarray,
    *,
    tau_s: float | np.ndarray = METABOLIC_TAU_S,
    initial_power_w: float | None = None,
    fast_fraction: float = 0.0,
    fast_tau_s: float = BREATH_FAST_TAU_S,
) -> np.ndarray:
    """Noise-free metabolic power, W, at times `t_s` for a schedule of segments.

    `tau_s` is one time constant or one per segment (the kinetics towards that segment's
    level). With `fast_fraction` f > 0 the power is the sum of two first-order responses to
    the same levels, (1 - f) with tau and f with `fast_tau_s` (an early fast component like
    the cardiodynamic phase of VO2 kinetics), each continuous across segments.
    `initial_power_w` is the level at the first segment's start (default: that segment's own
    level, i.e. the participant starts in steady state). Times before the first segment take
    the initial level; times in gaps or after the last segment relax to the last level.
    """
    seg = _check_segments(segments)
    t = np.asarray(t_s, dtype=float)
    starts, levels = seg[:, 0], seg[:, 2]
    tau = np.broadcast_to(np.asarray(tau_s, dtype=float), (len(seg),))
    if not np.all(tau > 0) or not fast_tau_s > 0:
        raise InputError("metabolic time constants must be positive (s)")
    if not 0.0 <= fast_fraction < 1.0:
        raise InputError(f"fast fraction must be in [0, 1), got {fast_fraction}")
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(seg) - 1)
    elapsed = np.clip(t - starts[k], 0.0, None)
    out = np.zeros(t.size)
    for weight, taus in ((1.0 - fast_fraction, tau), (fast_fraction, np.full(len(seg), fast_tau_s))):
        if weight == 0.0:
            continue
        # State at each segment start, propagated through the previous segment (and any gap).
        p_start = np.empty(len(seg))
        p_start[0] = levels[0] if initial_power_w is None else float(initial_power_w)
        for j in range(1, len(seg)):
            dt = starts[j] - starts[j - 1]
            p_start[j] = levels[j - 1] + (p_start[j - 1] - levels[j - 1]) * np.exp(-dt / taus[j - 1])
        out += weight * (levels[k] + (p_start[k] - levels[k]) * np.exp(-elapsed / taus[k]))
    return out


def breath_times_s(
    start_s: float,
    end_s: float,
    rng: np.random.Generator,
    *,
    interval_s: float = BREATH_INTERVAL_S,
    interval_cv: float = BREATH_INTERVAL_CV,
) -> np.ndarray:
    """Breath (end-expiration) times in (start_s, end_s], log-normal intervals, s."""
    sigma = np.sqrt(np.log1p(interval_cv**2))
    mu = np.log(interval_s) - 0.5 * sigma**2  # mean interval = interval_s
    n = int(np.ceil((end_s - start_s) / interval_s * 1.5)) + 10
    times = start_s + np.cumsum(rng.lognormal(mu, sigma, size=n))
    while times[-1] <= end_s:  # rare: draw more breaths
        extra = times[-1] + np.cumsum(rng.lognormal(mu, sigma, size=n))
        times = np.concatenate([times, extra])
    return times[times <= end_s]


def _ou_drift(t: np.ndarray, sd: float, tau_s: float, rng: np.random.Generator) -> np.ndarray:
    """Stationary Ornstein-Uhlenbeck samples at irregular times (exact discretisation)."""
    x = np.empty(t.size)
    if t.size == 0:
        return x
    z = rng.standard_normal(t.size)
    a = np.exp(-np.diff(t) / tau_s)
    x[0] = sd * z[0]
    b = sd * np.sqrt(1.0 - a * a)
    for i in range(1, t.size):
        x[i] = a[i - 1] * x[i - 1] + b[i - 1] * z[i]
    return x


def simulate_breaths(
    segments: Sequence[Segment],
    body_mass_kg: float,
    seed: int | np.random.Generator | None = 0,
    *,
    tau_s: float = METABOLIC_TAU_S,
    initial_power_w: float | None = None,
    interval_s: float = BREATH_INTERVAL_S,
    interval_cv: float = BREATH_INTERVAL_CV,
    noise_cv: float = BREATH_NOISE_CV,
    rer_noise_cv: float = BREATH_RER_NOISE_CV,
    drift_cv: float = BREATH_DRIFT_CV,
    drift_tau_s: float = BREATH_DRIFT_TAU_S,
    rer: float = SIMULATED_RER,
    tau_cv: float = BREATH_TAU_CV,
    fast_fraction: float = BREATH_FAST_FRACTION,
    fast_tau_s: float = BREATH_FAST_TAU_S,
) -> pd.DataFrame:
    """Simulated breath-by-breath recording of a schedule of (start_s, end_s, power_w).

    Returns a DataFrame in the generic CSV layout (`time_s`, `vo2_ml_per_min`,
    `vco2_ml_per_min`) covering the first segment's start to the last one's end, with
    `attrs` {"simulated": True, "label", "body_mass_kg", "seed", "tau_s", "rer", "noise_cv",
    "drift_cv", "interval_s"}. Set `noise_cv`, `rer_noise_cv` and `drift_cv` to 0 for
    noise-free data. `hipexo.io.gas.breaths_from_table` turns it into the reader's output.
    """
    seg = _check_segments(segments)
    if not body_mass_kg > 0:
        raise InputError(f"body mass must be positive, got {body_mass_kg} kg")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    t = breath_times_s(seg[0, 0], seg[-1, 1], rng, interval_s=interval_s, interval_cv=interval_cv)
    # Each transition's true time constant scatters around tau_s (log-normal, median
    # tau_s x BREATH_TAU_MEDIAN_RATIO when tau_cv > 0): the estimator's fixed 42 s is then
    # a model mismatch, the main error of short bouts (module doc).
    if tau_cv > 0:
        st = np.sqrt(np.log1p(tau_cv**2))
        taus = tau_s * BREATH_TAU_MEDIAN_RATIO * rng.lognormal(0.0, st, len(seg))
    else:
        taus = np.full(len(seg), float(tau_s))
    power = model_power_w(seg, t, tau_s=taus, initial_power_w=initial_power_w,
                          fast_fraction=fast_fraction, fast_tau_s=fast_tau_s)
    drift = _ou_drift(t, drift_cv, drift_tau_s, rng) if drift_cv > 0 else np.zeros(t.size)
    # Multiplicative noise keeps gas rates positive: log-normal with the requested SD.
    noise = np.exp(noise_cv * rng.standard_normal(t.size) - 0.5 * noise_cv**2)
    power_breath = power * (1.0 + drift) * noise
    vo2_ml_per_s = power_breath / (BROCKWAY_VO2 + BROCKWAY_VCO2 * rer)
    co2_noise = np.exp(rer_noise_cv * rng.standard_normal(t.size) - 0.5 * rer_noise_cv**2)
    vco2_ml_per_s = rer * vo2_ml_per_s * co2_noise
    df = pd.DataFrame(
        {"time_s": t, "vo2_ml_per_min": vo2_ml_per_s * 60.0, "vco2_ml_per_min": vco2_ml_per_s * 60.0}
    )
    df.attrs.update(
        simulated=True,
        label=SIMULATED_LABEL,
        body_mass_kg=float(body_mass_kg),
        seed=seed if isinstance(seed, int) else None,
        tau_s=float(tau_s),
        rer=float(rer),
        noise_cv=float(noise_cv),
        drift_cv=float(drift_cv),
        interval_s=float(interval_s),
        tau_cv=float(tau_cv),
        fast_fraction=float(fast_fraction),
    )
    return df


def write_breath_csv(df: pd.DataFrame, path: str | Path) -> Path:
    """Write simulated breaths as a generic CSV, labelled simulated.

    The file opens with comment lines (`# SIMULATED DATA ...`, `# body_mass_kg: ...`) and has
    a `simulated` column set to 1, so `hipexo.io.gas.read_gas_file` reads it back with
    attrs["simulated"] = True and the body mass.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = df[["time_s", "vo2_ml_per_min", "vco2_ml_per_min"]].copy()
    out["simulated"] = 1
    lines = [f"# {SIMULATED_LABEL}"]
    for key in ("body_mass_kg", "seed", "tau_s", "rer", "noise_cv", "drift_cv", "interval_s"):
        if df.attrs.get(key) is not None:
            lines.append(f"# {key}: {df.attrs[key]}")
    with path.open("w", newline="") as fh:
        fh.write("\n".join(lines) + "\n")
        out.to_csv(fh, index=False, float_format="%.6f")
    return path
