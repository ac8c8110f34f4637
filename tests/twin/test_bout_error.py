"""Short-bout steady-state errors of the breath generator against the published table."""

import numpy as np
import pytest

from hipexo.config.defaults import BOUT_ERROR_TABLE_PCT
from hipexo.twin.bout_error import bout_error_table, bout_errors_pct


@pytest.fixture(scope="module")
def table():
    return {r["length_min"]: r for r in bout_error_table(bout_errors_pct(n_bouts=120, seed=1))}


def test_error_vs_bout_length_matches_the_published_table(table):
    """Published MAE (Zhang 2017 data, Martin & Collins): 31, 10, 4-5, 2, 1 % at 0.5-4 min.
    The published figures are single numbers; their scatter is taken as +-40 % of each (at
    least +-1 point), about the spread of a re-analysis of ~10 people."""
    for length, published in BOUT_ERROR_TABLE_PCT.items():
        got = table[length]["mean_abs_error_pct"]
        assert abs(got - published) <= max(0.4 * published, 1.0), (length, got, published)
    maes = [table[L]["mean_abs_error_pct"] for L in sorted(table)]
    assert all(a > b for a, b in zip(maes, maes[1:], strict=False))  # longer is better


def test_short_bouts_are_biased_high(table):
    assert table[0.5]["bias_pct"] > 0.5 * table[0.5]["mean_abs_error_pct"]
    assert table[1.0]["bias_pct"] > 0.0
    assert abs(table[4.0]["bias_pct"]) < table[4.0]["mean_abs_error_pct"]


def test_noise_free_first_order_kinetics_give_exact_estimates():
    """With the estimator's own model (one tau = 42 s, no noise) every bout length is exact."""
    quiet = dict(noise_cv=0.0, rer_noise_cv=0.0, drift_cv=0.0, tau_cv=0.0, fast_fraction=0.0)
    errs = bout_errors_pct(n_bouts=3, seed=2, tau_s=42.0, **quiet)
    for e in errs.values():
        np.testing.assert_allclose(e, 0.0, atol=1e-6)
