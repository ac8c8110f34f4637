import numpy as np

from hipexo.control.config import ControllerConfig
from hipexo.tuning.grids import paper_grids
from hipexo.tuning.sweep import evaluate, run_tuning
from hipexo.twin.config import TwinConfig


def test_one_point_repeats_exactly():
    setting = {"stiffness_n_per_m": 4438.0, "kp": 95.0, "ki": 0.0, "kd": 0.0}
    task = (ControllerConfig(), TwinConfig(), setting, 30.0, (0, 1))
    a, b = evaluate(task), evaluate(task)
    assert a == b  # fixed seeds: bit-identical metrics
    assert a["strides"] >= 20  # 27 strides in 30 s, minus the 3 to detect and 1 to fade in


def test_parallel_sweep_equals_serial_and_follows_the_sequence():
    g = paper_grids()
    grids = {"stiffness": g["stiffness"][[0, 4]], "kp": np.array([10.0, 95.0]),
             "ki": np.array([0.0, 0.025]), "kd": np.array([0.0, 0.2])}
    seen = []
    par = run_tuning(grids=grids, duration_s=12.0, seeds=(3,), workers=2,
                     progress=lambda done, total: seen.append((done, total)))
    ser = run_tuning(grids=grids, duration_s=12.0, seeds=(3,), workers=1)
    assert par.sweeps == ser.sweeps and par.best == ser.best
    assert seen == [(i, 8) for i in range(1, 9)]
    # each sweep holds the previous sweeps' choices: the Kp sweep runs at the chosen spring
    kp_points = [p for p in par.points if p["sweep"] == "kp"]
    assert {p["stiffness_n_per_m"] for p in kp_points} == {par.sweeps[0]["best_value"]}
    assert par.sweeps[1]["fixed"]["stiffness_n_per_m"] == par.sweeps[0]["best_value"]
    assert par.best["kp"] == 95.0  # Kp 10 tracks far worse on every metric
