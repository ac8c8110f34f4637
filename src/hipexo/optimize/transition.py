"""One evaluation's metabolic estimate: the first-order fit across the transition into it.

The profile changes at `t0_s` (a stride boundary); the breaths from there to the end of the
bout are fitted with y(t) = y_ss + (y0 - y_ss) exp(-(t - t0)/tau), tau fixed at 42 s
(Selinger & Donelan 2014), by `hipexo.analysis.steady_state.steady_state_exponential` (the
same estimator as short trials of the study). y0 is free, so the bout need not start from a
steady state and need not reach one: a 1-minute bout after any previous condition is usable,
only noisier. The estimate is turned into net W/kg (minus standing rest, over body mass) and
into a change against the session's Power-Off reference, with its standard error.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hipexo.analysis.metabolic import metabolic_power_w
from hipexo.analysis.steady_state import steady_state_exponential
from hipexo.config.defaults import METABOLIC_TAU_S


@dataclass(frozen=True)
class BoutEstimate:
    """Steady net metabolic power of one bout, W/kg, with its SE and the breaths used."""

    net_w_per_kg: float
    se_w_per_kg: float
    n_breaths: int
    t0_s: float
    end_s: float

    def as_dict(self) -> dict:
        return asdict(self)


def power_from_breaths(df) -> tuple[np.ndarray, np.ndarray]:
    """(time_s, gross W) from a reader's table (`time_s`, `vo2_ml_per_s`, `vco2_ml_per_s`)."""
    t = df["time_s"].to_numpy(dtype=float)
    return t, metabolic_power_w(df["vo2_ml_per_s"].to_numpy(float), df["vco2_ml_per_s"].to_numpy(float))


def estimate_bout(
    t_s: np.ndarray,
    gross_w: np.ndarray,
    t0_s: float,
    end_s: float,
    *,
    rest_w_per_kg: float,
    body_mass_kg: float,
    tau_s: float = METABOLIC_TAU_S,
) -> BoutEstimate:
    """Fit the breaths in (t0_s, end_s] (InputError when too few, from the estimator)."""
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(gross_w, dtype=float)
    sel = (t > t0_s) & (t <= end_s)
    ss = steady_state_exponential(t[sel], y[sel], t0_s=t0_s, end_s=end_s, tau_s=tau_s)
    return BoutEstimate(
        net_w_per_kg=ss.value / body_mass_kg - rest_w_per_kg,
        se_w_per_kg=ss.se / body_mass_kg,
        n_breaths=ss.n_breaths,
        t0_s=float(t0_s),
        end_s=float(end_s),
    )


def change_pct(net_w_per_kg: float, se_w_per_kg: float, ref_w_per_kg: float,
               ref_se_w_per_kg: float = 0.0) -> tuple[float, float]:
    """(change vs the reference, %, and its SE by the delta method, independent errors)."""
    r = net_w_per_kg / ref_w_per_kg
    se = 100.0 * abs(r) * math.hypot(se_w_per_kg / net_w_per_kg if net_w_per_kg else 0.0,
                                     ref_se_w_per_kg / ref_w_per_kg)
    return 100.0 * (r - 1.0), se
