import numpy as np
import pandas as pd
import pytest
from scipy import stats

from hipexo.stats.paired import condition_summary, paired_t, paired_tests


def test_paired_t_equals_scipy_ttest_rel():
    rng = np.random.default_rng(0)
    a = rng.normal(3.0, 1.0, 10)
    b = a + rng.normal(0.4, 0.5, 10)
    got = paired_t(a, b)
    ref = stats.ttest_rel(a, b)
    assert got["t"] == pytest.approx(ref.statistic, rel=1e-12)
    assert got["p_value"] == pytest.approx(ref.pvalue, rel=1e-10)
    assert got["df"] == 9 and got["mean_difference"] == pytest.approx(np.mean(a - b))


def test_paired_tests_drop_incomplete_pairs_and_report_percent():
    rng = np.random.default_rng(1)
    rows = []
    for i in range(8):
        base = rng.normal(3.0, 0.3)
        for cond, shift in (("Power-Off", 0.0), ("No-Exo", -0.4), ("E42-M12", -0.25)):
            v = base + shift + rng.normal(0, 0.1)
            if i == 3 and cond == "E42-M12":
                v = np.nan  # a missing trial
            rows.append({"participant": i, "condition": cond, "net": v})
    d = pd.DataFrame(rows)
    out = paired_tests(d, "net", ["E42-M12"], ["Power-Off", "No-Exo"])
    assert [(r["condition"], r["reference"]) for r in out] == [
        ("E42-M12", "Power-Off"), ("E42-M12", "No-Exo")]
    wide = d.pivot(index="participant", columns="condition", values="net").drop(index=3)
    ref = stats.ttest_rel(wide["E42-M12"], wide["Power-Off"])
    assert out[0]["n"] == 7 and out[0]["p_value"] == pytest.approx(ref.pvalue, rel=1e-10)
    pct = 100 * np.mean(wide["E42-M12"] - wide["Power-Off"]) / np.mean(wide["Power-Off"])
    assert out[0]["percent_difference"] == pytest.approx(pct)


def test_condition_summary_mean_and_standard_error():
    d = pd.DataFrame({"condition": ["a"] * 4 + ["b"] * 2, "v": [1.0, 2.0, 3.0, 4.0, 5.0, np.nan]})
    s = condition_summary(d, "v").set_index("condition")
    assert s.loc["a", "mean"] == 2.5
    assert s.loc["a", "se"] == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)
    assert s.loc["b", "n"] == 1 and np.isnan(s.loc["b", "se"])
