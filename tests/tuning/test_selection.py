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


def test_keep_first_unless_clearly_better():
    m = {
        "within_stride_rmse_nm": np.array([1.00, 0.99, 1.10]),
        "between_stride_rmse_nm": np.array([0.01, 0.01, 0.01]),
        "oscillation_level": np.array([0.02, 0.02, 0.02]),
    }
    assert best_index(m) == 1
    assert best_index(m, keep_first_within=0.005) == 1  # 1 % better: more than 0.5 %
    assert best_index(m, keep_first_within=0.02) == 0  # but not more than 2 %
