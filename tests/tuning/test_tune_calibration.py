"""`hipexo tune` end to end on the paper's grids, held to the calibration targets.

Targets (paper §3.1, Figure 4): best Kp within 80-110 of 10-110; no Ki > 0 better than Ki = 0
by more than 5 % in within-stride RMSE; within-stride RMSE varies < 10 % across Kd 0-0.2; the
4438 N/m spring within 15 % of the best spring; within-stride RMSE at the optimum 0.7-1.5 Nm.
"""

import json

import numpy as np
import pytest

from hipexo.cli import main


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune")
    import io
    from contextlib import redirect_stdout

    buf = io.StringIO()
    with redirect_stdout(buf):
        code = main(["tune", "--json", "--out", str(out)])
    assert code == 0
    return json.loads(buf.getvalue()), out


def _sweep(result, parameter):
    return next(s for s in result["sweeps"] if s["parameter"] == parameter)


def test_json_contract(tuned):
    result, out = tuned
    assert [s["parameter"] for s in result["sweeps"]] == ["stiffness", "kp", "ki", "kd"]
    for s in result["sweeps"]:
        for m in ("within_stride_rmse_nm", "between_stride_rmse_nm", "oscillation_level"):
            assert len(s[m]) == len(s["values"])
    assert set(result["best"]) == {"stiffness_n_per_m", "kp", "ki", "kd"}
    assert result["note"].startswith("built in, not found")  # the choice is calibrated in
    assert len(_sweep(result, "stiffness")["values"]) == 9
    assert (out / "tuning.png").stat().st_size > 10_000
    csv = (out / "tuning_points.csv").read_text().splitlines()
    assert len(csv) == 1 + sum(len(s["values"]) for s in result["sweeps"])
    import pandas as pd

    points = pd.read_csv(out / "tuning_points.csv")
    assert points["simulated"].all() and points["strides"].min() >= 30  # per leg and seed


def test_calibration_targets(tuned):
    result, _ = tuned
    kp = _sweep(result, "kp")
    assert 80 <= result["best"]["kp"] <= 110
    ki = np.array(_sweep(result, "ki")["within_stride_rmse_nm"])
    assert ki[1:].min() >= 0.95 * ki[0]
    kd = np.array(_sweep(result, "kd")["within_stride_rmse_nm"])
    assert (kd.max() - kd.min()) / kd.min() < 0.10
    springs = _sweep(result, "stiffness")
    w = np.array(springs["within_stride_rmse_nm"])
    assert w[springs["values"].index(4438.0)] <= 1.15 * w.min()
    best_kp_rmse = kp["within_stride_rmse_nm"][kp["values"].index(result["best"]["kp"])]
    assert 0.7 <= best_kp_rmse <= 1.5


def test_bad_duration_is_exit_2(capsys):
    assert main(["tune", "--duration", "5"]) == 2
    assert "duration" in capsys.readouterr().err
