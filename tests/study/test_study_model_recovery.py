"""The study's mixed models recover generating coefficients as the noise goes to zero."""

import numpy as np
import pandas as pd
import pytest

from hipexo.study.statistics import fit_models

GENERATING = {
    "metabolic_change_pct": {"Mag:Tim": -1.68},
    "hip_bio_moment_mean_nm_per_kg": {"Mag:Tim": -0.011, "(Intercept)": 0.361},
    "preload_burst_mean_w_per_kg": {"Mag:Tim2": 0.001, "(Intercept)": -1.759},
    "push_off_burst_mean_w_per_kg": {"Mag:Tim": -0.114, "Mag": 3.470, "(Intercept)": 1.873},
}
X = {"Mag:Tim2": lambda m, t: m * t * t, "Mag:Tim": lambda m, t: m * t, "Mag": lambda m, t: m,
     "(Intercept)": lambda m, t: 1.0}


def _table(noise_sd, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    # participant random intercepts, centred: the fixed intercept is then the generating one
    us = rng.normal(0, 1, (10, len(GENERATING)))
    us -= us.mean(axis=0)
    for i in range(10):
        u = us[i]
        for tim in (21, 28, 35, 42, 49):
            for mag in (0.06, 0.12):
                row = {"participant": f"P{i:02d}", "condition": f"T{tim}-M{int(mag * 100):02d}",
                       "kind": "powered", "magnitude_nm_per_kg": mag, "end_timing_pct": tim,
                       "preload_w_per_kg": 0.0, "push_off_w_per_kg": 0.0}
                for j, (col, coefs) in enumerate(GENERATING.items()):
                    scale = abs(coefs.get("(Intercept)", 10.0))
                    row[col] = sum(c * X[t](mag, tim) for t, c in coefs.items()) \
                        + 0.05 * scale * u[j] + noise_sd * scale * rng.standard_normal()
                rows.append(row)
    t = pd.DataFrame(rows)
    t["preload_w_per_kg"] = t.preload_burst_mean_w_per_kg * 0.2 + 1e-3 * np.arange(len(t)) % 7
    t["push_off_w_per_kg"] = t.push_off_burst_mean_w_per_kg * 0.2 + 1e-3 * np.arange(len(t)) % 5
    return t


@pytest.mark.parametrize("noise_sd", [1e-4])
def test_generating_coefficients_are_recovered(noise_sd):
    models = fit_models(_table(noise_sd), elimination="plain")
    names = {"metabolic_change_pct": "metabolic", "hip_bio_moment_mean_nm_per_kg": "hip_moment",
             "preload_burst_mean_w_per_kg": "preload_burst_mean",
             "push_off_burst_mean_w_per_kg": "push_off_burst_mean"}
    for col, coefs in GENERATING.items():
        m = models[names[col]]
        for term, c in coefs.items():
            assert term in m["terms"], (col, m["terms"])
            assert m["coefficients"][term] == pytest.approx(c, rel=1e-3, abs=1e-6)
        for term in set(m["terms"]) - set(coefs):  # a term the data lack is ~0 if kept
            assert abs(m["coefficients"][term]) < 1e-3
