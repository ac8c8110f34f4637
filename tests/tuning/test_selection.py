import numpy as np

from hipexo.tuning.selection import balanced_scores, best_index


def test_scores_by_hand():
    # within: [2, 1, 3] -> [0.5, 0, 1]; between: [0, 1, 1] -> [0, 1, 1]; osc: [5, 5, 5] -> 0
    m = {
        "within_stride_rmse_nm": np.array([2.0, 1.0, 3.0]),
        "between_stride_rmse_nm": np.array([0.0, 1.0, 1.0]),
        "oscillation_level": np.array([5.0, 5.0, 5.0]),
    }
    np.testing.assert_allclose(balanced_scores(m), [0.25, 0.25, 0.75])
    assert best_index(m) == 0  # tie goes to the first point


def test_tolerance_keeps_the_simplest_setting():
    m = {
        "within_stride_rmse_nm": np.array([1.00, 0.99, 1.10]),
        "between_stride_rmse_nm": np.array([0.01, 0.01, 0.01]),
        "oscillation_level": np.array([0.02, 0.02, 0.02]),
    }
    # scaled within-stride RMSE [1/11, 0, 1] -> scores [0.045, 0, 0.5]
    assert best_index(m) == 1
    assert best_index(m, tolerance=0.01) == 1
    assert best_index(m, tolerance=0.05) == 0
    m["within_stride_rmse_nm"] = np.array([1.00, 0.999, 2.0])
    assert best_index(m, tolerance=0.01) == 0
