import numpy as np
import pytest

from hipexo.tuning.selection import balanced_scores, best_index


def test_scores_by_hand():
    # ranges: within 2, between 2, osc 0 -> common scale 2
    # within [2, 1, 3] -> [0.5, 0, 1] x 1/2; between [0, 2, 2] -> [0, 1, 1] x 1/4; osc flat
    m = {
        "within_stride_rmse_nm": np.array([2.0, 1.0, 3.0]),
        "between_stride_rmse_nm": np.array([0.0, 2.0, 2.0]),
        "oscillation_level": np.array([5.0, 5.0, 5.0]),
    }
    np.testing.assert_allclose(balanced_scores(m), [0.25, 0.25, 0.75])
    assert best_index(m) == 0  # tie goes to the first point


def test_a_metric_that_barely_varies_does_not_decide():
    # the twin's Kp 10 / 50 / 95 (Nm, Nm, Nm^2 s); the oscillation enters as its square root
    m = {
        "within_stride_rmse_nm": np.array([3.09, 1.17, 0.71]),
        "between_stride_rmse_nm": np.array([0.027, 0.039, 0.048]),
        "oscillation_level": np.array([0.0060, 0.0066, 0.0102]),
    }
    osc = np.sqrt(m["oscillation_level"])
    scale = 3.09 - 0.71  # the largest range: the within-stride RMSE's
    expected = (0.5 * (m["within_stride_rmse_nm"] - 0.71) + 0.25 * (m["between_stride_rmse_nm"] - 0.027)
                + 0.25 * (osc - osc[0])) / scale
    np.testing.assert_allclose(balanced_scores(m), expected)
    assert best_index(m) == 2
    # each metric min-max scaled on its own would pick Kp 50: [0.5, 0.276, 0.5]
    own = sum(w * (x - x.min()) / np.ptp(x) for w, x in zip((0.5, 0.25, 0.25), m.values(), strict=True))
    assert int(np.argmin(own)) == 1 and own[1] == pytest.approx(0.276, abs=1e-3)


def test_non_finite_counts_as_worst():
    m = {"within_stride_rmse_nm": np.array([1.0, np.nan, 2.0]),
         "between_stride_rmse_nm": np.zeros(3), "oscillation_level": np.zeros(3)}
    np.testing.assert_allclose(balanced_scores(m), [0.0, 0.5, 0.5])


def test_keep_first_unless_clearly_better():
    m = {
        "within_stride_rmse_nm": np.array([1.00, 0.99, 1.10]),
        "between_stride_rmse_nm": np.array([0.01, 0.01, 0.01]),
        "oscillation_level": np.array([0.02, 0.02, 0.02]),
    }
    assert best_index(m) == 1
    assert best_index(m, keep_first_within=0.005) == 1  # 1 % better: more than 0.5 %
    assert best_index(m, keep_first_within=0.02) == 0  # but not more than 2 %
