"""The study's statistics (paper §2.5, DESIGN §9) on the tidy table of trials.

- Metabolic change vs Power-Off, per participant: 100 (net - net_Power-Off) / net_Power-Off.
- Per condition: mean, SD, SE and n of every variable.
- Mixed models (random intercept per participant), backward elimination from
  ``y ~ Mag:Tim2 + Mag:Tim + Mag + 1`` on the ten powered conditions, for the metabolic change
  (%) and for the mean biological hip extension moment (Nm/kg), the preload and the push-off
  work rates (W/kg). Mag and Tim are the *desired* peak magnitude (Nm/kg) and end timing (%),
  as in the paper's Equation 1, or with ``predictors="delivered"`` the values measured in
  each trial. Elimination is hierarchical in timing by default (`hipexo.stats.stepwise`).
- Paired t-tests of every powered condition vs Power-Off and vs No-Exo.
- The best condition: the largest mean metabolic reduction vs Power-Off.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from hipexo.stats.paired import condition_summary, paired_tests
from hipexo.stats.stepwise import backward_eliminate
from hipexo.study.protocol import NO_EXO, POWER_OFF, REFERENCES

#: Variables analysed with mixed models: column -> (name in the JSON, unit)
MODELLED = {
    "metabolic_change_pct": ("metabolic", "%"),
    "hip_bio_moment_mean_nm_per_kg": ("hip_moment", "Nm/kg"),
    "preload_w_per_kg": ("preload", "W/kg"),
    "push_off_w_per_kg": ("push_off", "W/kg"),
    # burst work / burst duration: the kind the paper's preload and push-off equations are, by
    # their size (DESIGN §8); both kinds are modelled and reported
    "preload_burst_mean_w_per_kg": ("preload_burst_mean", "W/kg"),
    "push_off_burst_mean_w_per_kg": ("push_off_burst_mean", "W/kg"),
}
SUMMARISED = [
    "net_metabolic_w_per_kg", "metabolic_change_pct", "gross_w_per_kg",
    "hip_bio_moment_mean_nm_per_kg", "collision_w_per_kg", "rebound_w_per_kg",
    "preload_w_per_kg", "push_off_w_per_kg", "collision_burst_mean_w_per_kg",
    "rebound_burst_mean_w_per_kg", "preload_burst_mean_w_per_kg", "push_off_burst_mean_w_per_kg",
    "delivered_end_timing_pct",
    "delivered_magnitude_nm_per_kg", "stride_time_s",
]
TESTED = ["net_metabolic_w_per_kg", "hip_bio_moment_mean_nm_per_kg", "preload_w_per_kg",
          "push_off_w_per_kg", "preload_burst_mean_w_per_kg", "push_off_burst_mean_w_per_kg"]


def add_metabolic_change(trials: pd.DataFrame) -> pd.DataFrame:
    """Column metabolic_change_pct: each trial's net power vs its participant's Power-Off."""
    po = trials[trials.condition == POWER_OFF].set_index("participant")["net_metabolic_w_per_kg"]
    ref = trials.participant.map(po)
    out = trials.copy()
    out["metabolic_change_pct"] = 100.0 * (out.net_metabolic_w_per_kg - ref) / ref
    return out


def model_table(trials: pd.DataFrame, predictors: str = "desired") -> pd.DataFrame:
    """Rows of the powered conditions with the model's predictor columns Mag and Tim."""
    powered = trials[trials.kind == "powered"].copy()
    if predictors == "delivered":
        powered["Mag"] = powered.delivered_magnitude_nm_per_kg
        powered["Tim"] = powered.delivered_end_timing_pct
    else:
        powered["Mag"] = powered.magnitude_nm_per_kg
        powered["Tim"] = powered.end_timing_pct
    return powered


def eliminate(job: tuple) -> dict:
    """One variable's backward elimination, job = (data, hierarchy) of `model_jobs`."""
    d, hierarchy = job
    return backward_eliminate(d, hierarchy=hierarchy).as_dict()


def model_jobs(trials: pd.DataFrame, predictors: str = "desired",
               elimination: str = "hierarchical") -> list[tuple]:
    """The (data, hierarchy) of every modelled variable, in `MODELLED` order (independent)."""
    hierarchy = {} if elimination == "plain" else None
    table = model_table(trials, predictors)
    jobs = []
    for column in MODELLED:
        d = table[["participant", "Mag", "Tim", column]].rename(columns={column: "y"})
        d = d[np.isfinite(d.y) & np.isfinite(d.Mag) & np.isfinite(d.Tim)]
        jobs.append((d, hierarchy))
    return jobs


def collect_models(fits: list[dict], predictors: str, elimination: str) -> dict[str, dict]:
    """The `eliminate` results of `model_jobs` keyed by the variables' short names."""
    return {name: {**fit, "variable": column, "unit": unit, "predictors": predictors,
                   "elimination_rule": elimination}
            for (column, (name, unit)), fit in zip(MODELLED.items(), fits, strict=True)}


def fit_models(trials: pd.DataFrame, predictors: str = "desired",
               elimination: str = "hierarchical") -> dict[str, dict]:
    """Backward-eliminated REML models of every modelled variable, keyed by short name.

    elimination: "hierarchical" (Mag:Tim kept while Mag:Tim2 is in, `hipexo.stats.stepwise`)
    or "plain" (every term a candidate at every step).
    """
    fits = [eliminate(j) for j in model_jobs(trials, predictors, elimination)]
    return collect_models(fits, predictors, elimination)


def summaries(trials: pd.DataFrame) -> pd.DataFrame:
    """Tidy per-condition summary: condition, variable, mean, sd, se, n."""
    parts = [condition_summary(trials, v) for v in SUMMARISED if v in trials.columns]
    return pd.concat(parts, ignore_index=True)


def all_paired_tests(trials: pd.DataFrame) -> list[dict]:
    powered = trials[trials.kind == "powered"].condition.unique().tolist()
    out = []
    for v in TESTED:
        out += paired_tests(trials, v, powered, list(REFERENCES))
    return out


def best_condition(trials: pd.DataFrame, tests: list[dict]) -> dict:
    """The powered condition with the largest mean metabolic reduction vs Power-Off."""
    powered = trials[trials.kind == "powered"]
    means = powered.groupby("condition").metabolic_change_pct.mean()
    best = str(means.idxmin())
    rows = powered[powered.condition == best]
    net = trials.groupby("condition").net_metabolic_w_per_kg.mean()
    test = {(t["condition"], t["reference"]): t for t in tests
            if t["variable"] == "net_metabolic_w_per_kg"}
    first = rows.iloc[0]
    return {
        "condition": best,
        "end_timing_pct": float(first.end_timing_pct),
        "magnitude_nm_per_kg": float(first.magnitude_nm_per_kg),
        "delivered_end_timing_pct": float(rows.delivered_end_timing_pct.mean()),
        "delivered_end_timing_sd_pct": float(rows.delivered_end_timing_pct.std(ddof=1)),
        "delivered_magnitude_nm_per_kg": float(rows.delivered_magnitude_nm_per_kg.mean()),
        "delivered_magnitude_sd_nm_per_kg": float(rows.delivered_magnitude_nm_per_kg.std(ddof=1)),
        "metabolic_change_pct": float(rows.metabolic_change_pct.mean()),
        "metabolic_change_sd_pct": float(rows.metabolic_change_pct.std(ddof=1)),
        "p_vs_power_off": test.get((best, POWER_OFF), {}).get("p_value", float("nan")),
        "p_vs_no_exo": test.get((best, NO_EXO), {}).get("p_value", float("nan")),
        "no_exo_below_best_pct": float(100.0 * (net[best] - net[NO_EXO]) / net[best])
        if NO_EXO in net.index else float("nan"),
    }
