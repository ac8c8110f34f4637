"""Metabolic power from breath-by-breath gas exchange.

Equations (energy per litre of gas; with rates in mL/s the result is in W because
1 kJ/L x 1 mL/s = 1 W):

    Brockway 1987:              P = 16.58 VO2 + 4.51 VCO2   (urinary nitrogen neglected)
    Peronnet & Massicotte 1991: P = 16.89 VO2 + 4.84 VCO2
    Weir 1949:                  P = 4.184 (3.941 VO2 + 1.106 VCO2)

Net metabolic power = walking - standing rest (paper §2.4), normalised by body mass (W/kg).
RER = VCO2 / VO2, per breath and over consecutive 30-s windows; windows with RER > 1.0 are
flagged (non-oxidative contribution: the equations no longer hold).

The one-call API for a trial is `estimate_metabolic_power(breaths, ...)`, where `breaths` is
the DataFrame `hipexo.io.gas.read_gas_file` returns (`time_s`, `vo2_ml_per_s`,
`vco2_ml_per_s`). Steady-state estimators live in `hipexo.analysis.steady_state` and are
re-exported here.

Example
-------
>>> round(float(metabolic_power_w(20.0, 16.0)), 2)   # 1.2 L/min O2, 0.96 L/min CO2
403.76
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from hipexo.analysis.steady_state import (
    SteadyState,
    fit_exponential_batch,
    steady_state_exponential,
    steady_state_mean,
)
from hipexo.config.defaults import (
    BROCKWAY_VCO2,
    BROCKWAY_VO2,
    METABOLIC_TAU_S,
    PERONNET_VCO2,
    PERONNET_VO2,
    RER_FLAG,
    RER_WINDOW_S,
    STEADY_STATE_WINDOW_S,
    WEIR_VCO2,
    WEIR_VO2,
)
from hipexo.errors import InputError

__all__ = [
    "EQUATIONS",
    "MetabolicEstimate",
    "SteadyState",
    "estimate_metabolic_power",
    "fit_exponential_batch",
    "metabolic_power_w",
    "net_metabolic_power_w_per_kg",
    "rer",
    "rer_flagged_windows",
    "steady_state_exponential",
    "steady_state_mean",
]

#: name -> (W per mL/s of O2, W per mL/s of CO2)
EQUATIONS: dict[str, tuple[float, float]] = {
    "brockway": (BROCKWAY_VO2, BROCKWAY_VCO2),
    "peronnet": (PERONNET_VO2, PERONNET_VCO2),
    "weir": (WEIR_VO2, WEIR_VCO2),
}


def _coefficients(equation: str) -> tuple[float, float]:
    try:
        return EQUATIONS[equation.lower()]
    except KeyError:
        raise InputError(
            f"unknown equation {equation!r}; choose one of {', '.join(EQUATIONS)}"
        ) from None


def metabolic_power_w(vo2_ml_per_s, vco2_ml_per_s, equation: str = "brockway") -> np.ndarray:
    """Metabolic power, W, from O2 uptake and CO2 output rates in mL/s (STPD).

    `equation` is "brockway" (default, paper §2.4), "peronnet" or "weir".
    """
    a, b = _coefficients(equation)
    return a * np.asarray(vo2_ml_per_s, dtype=float) + b * np.asarray(vco2_ml_per_s, dtype=float)


def rer(vo2_ml_per_s, vco2_ml_per_s) -> np.ndarray:
    """Respiratory exchange ratio VCO2/VO2 per breath (NaN where VO2 is zero)."""
    vo2 = np.asarray(vo2_ml_per_s, dtype=float)
    vco2 = np.asarray(vco2_ml_per_s, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = vco2 / vo2
    return np.where(vo2 > 0, out, np.nan)


def rer_flagged_windows(
    t_s,
    vo2_ml_per_s,
    vco2_ml_per_s,
    *,
    window_s: float = RER_WINDOW_S,
    threshold: float = RER_FLAG,
) -> list[dict]:
    """Time windows where RER exceeds `threshold`.

    The breaths are cut into consecutive `window_s` windows from the first breath; a window's
    RER is sum(VCO2) / sum(VO2) over its breaths (single breaths scatter too much: with 10 %
    noise one breath in eight would cross 1.0 at a true RER of 0.85). Adjacent flagged windows
    are merged. Returns a list of {"start_s", "end_s", "rer_max"}.
    """
    t = np.asarray(t_s, dtype=float)
    if t.size == 0:
        return []
    idx = np.floor((t - t[0]) / window_s).astype(int)
    n_win = int(idx[-1]) + 1
    o2 = np.bincount(idx, weights=np.asarray(vo2_ml_per_s, dtype=float), minlength=n_win)
    co2 = np.bincount(idx, weights=np.asarray(vco2_ml_per_s, dtype=float), minlength=n_win)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(o2 > 0, co2 / o2, np.nan)
    flagged = r > threshold
    windows: list[dict] = []
    k = 0
    while k < n_win:
        if not flagged[k]:
            k += 1
            continue
        j = k
        while j + 1 < n_win and flagged[j + 1]:
            j += 1
        windows.append(
            {
                "start_s": float(t[0] + k * window_s),
                "end_s": float(min(t[0] + (j + 1) * window_s, t[-1])),
                "rer_max": float(np.nanmax(r[k : j + 1])),
            }
        )
        k = j + 1
    return windows


def net_metabolic_power_w_per_kg(gross_w: float, rest_w: float, body_mass_kg: float) -> float:
    """Net metabolic power (walking - standing rest) per kg of body mass, W/kg."""
    if not body_mass_kg > 0:
        raise InputError(f"body mass must be positive, got {body_mass_kg} kg")
    return (float(gross_w) - float(rest_w)) / float(body_mass_kg)


@dataclass(frozen=True)
class MetabolicEstimate:
    """The steady-state metabolic power of one trial.

    gross_w: steady-state metabolic power, W; steady: the estimator's details (SteadyState on
    power in W); equation; rer_mean: sum(VCO2)/sum(VO2) over the breaths used; rer_flagged:
    windows with RER > 1.0; t_s/power_w: the breaths of the selected window (for plots).
    """

    gross_w: float
    steady: SteadyState
    equation: str
    rer_mean: float
    rer_flagged: list[dict]
    t_s: np.ndarray = field(repr=False)
    power_w: np.ndarray = field(repr=False)

    @property
    def breaths(self) -> int:
        return self.steady.n_breaths

    def w_per_kg(self, body_mass_kg: float) -> float:
        if not body_mass_kg > 0:
            raise InputError(f"body mass must be positive, got {body_mass_kg} kg")
        return self.gross_w / body_mass_kg


def estimate_metabolic_power(
    breaths,
    *,
    method: str = "exp",
    start_s: float | None = None,
    end_s: float | None = None,
    equation: str = "brockway",
    tau_s: float = METABOLIC_TAU_S,
    fit_tau: bool = False,
    window_s: float = STEADY_STATE_WINDOW_S,
) -> MetabolicEstimate:
    """Steady-state metabolic power of one trial from its breaths.

    Parameters
    ----------
    breaths : DataFrame (or mapping of arrays) with `time_s`, `vo2_ml_per_s`, `vco2_ml_per_s`.
    method : "exp" (first-order asymptote after the transition at `start_s`) or "mean"
        (mean of the final `window_s` before `end_s`).
    start_s, end_s : the trial, as times in the file, s. For "exp", `start_s` is the condition
        change (default: first breath).
    equation : "brockway" | "peronnet" | "weir".
    tau_s, fit_tau : fixed time constant (42 s) or fitted (exp only).
    """
    for col in ("time_s", "vo2_ml_per_s", "vco2_ml_per_s"):
        if col not in breaths:
            raise InputError(f"breath table has no {col!r} column")
    t = np.asarray(breaths["time_s"], dtype=float)
    vo2 = np.asarray(breaths["vo2_ml_per_s"], dtype=float)
    vco2 = np.asarray(breaths["vco2_ml_per_s"], dtype=float)
    if start_s is not None and end_s is not None and end_s <= start_s:
        raise InputError(f"--end ({end_s} s) must be after --start ({start_s} s)")
    power = metabolic_power_w(vo2, vco2, equation)
    if method == "exp":
        steady = steady_state_exponential(
            t, power, t0_s=start_s, end_s=end_s, tau_s=tau_s, fit_tau=fit_tau
        )
    elif method == "mean":
        steady = steady_state_mean(t, power, window_s=window_s, start_s=start_s, end_s=end_s)
    else:
        raise InputError(f"unknown method {method!r}; choose exp or mean")
    sel = (t >= steady.start_s) & (t <= steady.end_s)
    o2, co2 = vo2[sel], vco2[sel]
    rer_mean = float(co2.sum() / o2.sum()) if o2.sum() > 0 else float("nan")
    return MetabolicEstimate(
        gross_w=steady.value,
        steady=steady,
        equation=equation.lower(),
        rer_mean=rer_mean,
        rer_flagged=rer_flagged_windows(t[sel], o2, co2),
        t_s=t[sel],
        power_w=power[sel],
    )
