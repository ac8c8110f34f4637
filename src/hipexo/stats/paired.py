"""Per-condition summaries and paired t-tests across participants (paper §2.5).

`condition_summary` gives mean, SD, SE (= SD / sqrt(n), SD with n - 1) and n per condition.
`paired_tests` compares each powered condition with each reference (Power-Off, No-Exo) by a
paired t-test over the participants who have both values: d_i = a_i - b_i,
t = mean(d) / (sd(d) / sqrt(n)), df = n - 1, two-sided p (Student 1908).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from hipexo.errors import InputError


def condition_summary(
    data: pd.DataFrame, value: str, *, condition: str = "condition"
) -> pd.DataFrame:
    """One row per condition (in order of first appearance): mean, sd, se, n of `value`."""
    if value not in data.columns:
        raise InputError(f"summary: no column {value!r}")
    rows = []
    for cond, sub in data.groupby(condition, sort=False):
        v = np.asarray(sub[value], dtype=float)
        v = v[np.isfinite(v)]
        n = len(v)
        sd = float(np.std(v, ddof=1)) if n > 1 else float("nan")
        rows.append(
            {
                condition: cond,
                "variable": value,
                "mean": float(np.mean(v)) if n else float("nan"),
                "sd": sd,
                "se": sd / np.sqrt(n) if n > 1 else float("nan"),
                "n": n,
            }
        )
    return pd.DataFrame(rows)


def paired_t(a: np.ndarray, b: np.ndarray) -> dict:
    """Paired two-sided t-test of a vs b (pairs with a NaN are dropped)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise InputError("paired t-test: the two samples differ in length")
    ok = np.isfinite(a) & np.isfinite(b)
    d = a[ok] - b[ok]
    n = len(d)
    if n < 2:
        return {"n": n, "mean_difference": float("nan"), "t": float("nan"), "df": max(n - 1, 0),
                "p_value": float("nan")}
    sd = float(np.std(d, ddof=1))
    mean = float(np.mean(d))
    t = mean / (sd / np.sqrt(n)) if sd > 0 else (np.inf * np.sign(mean) if mean else np.nan)
    p = float(2.0 * stats.t.sf(abs(t), n - 1)) if np.isfinite(t) else (0.0 if mean else 1.0)
    return {"n": n, "mean_difference": mean, "t": float(t), "df": n - 1, "p_value": p}


def paired_tests(
    data: pd.DataFrame,
    value: str,
    conditions: list[str],
    references: list[str],
    *,
    condition: str = "condition",
    participant: str = "participant",
) -> list[dict]:
    """Paired t-tests of each of `conditions` against each of `references`.

    Each entry: variable, condition, reference, n, mean_difference (condition - reference, in
    the unit of `value`), percent_difference (of the reference's mean), t, df, p_value.
    """
    wide = data.pivot_table(index=participant, columns=condition, values=value, aggfunc="mean")
    out = []
    for ref in references:
        if ref not in wide.columns:
            continue
        b = wide[ref].to_numpy()
        for cond in conditions:
            if cond not in wide.columns or cond == ref:
                continue
            a = wide[cond].to_numpy()
            res = paired_t(a, b)
            ok = np.isfinite(a) & np.isfinite(b)
            ref_mean = float(np.mean(b[ok])) if ok.any() else float("nan")
            pct = 100.0 * res["mean_difference"] / ref_mean if ref_mean else float("nan")
            out.append({"variable": value, "condition": cond, "reference": ref,
                        "percent_difference": pct, **res})
    return out
