"""The calibration's scoring, by hand (the search itself runs ~6 min: `python -m hipexo.tuning.calibrate`)."""

import math

import pytest

from hipexo.config import defaults as D
from hipexo.tuning.calibrate import BOX, rank, soft_score, violations


def _report(**kw):
    r = {"best": {"stiffness_n_per_m": 4438.0, "kp": 95.0, "ki": 0.0, "kd": 0.0},
         "within_at_best_nm": 1.06, "between_at_best_nm": 0.008, "oscillation_at_best": 0.014,
         "rise_above_best": 0.1, "ki_best_gain": 0.0, "kd_span": 0.01, "spring_4438_ratio": 1.0,
         "zero_rms_nm": 0.4, "zero_rms_cli_check_nm": 0.42, "end_timing_0p11_pct": 44.6,
         "peak_0p11_nm_per_kg": 0.11, "fuse_trips_0p11": 0}
    return r | kw


def test_soft_score_is_the_log_distance_to_the_paper():
    assert soft_score(_report()) == pytest.approx(0.0, abs=1e-12)
    # W e^0.15 (one tolerance) and B 2x (log 2 / 0.7): 1 + 0.990
    r = _report(within_at_best_nm=1.06 * math.exp(0.15), between_at_best_nm=0.016)
    assert soft_score(r) == pytest.approx(1.0 + math.log(2.0) / 0.7)


def test_violations_name_each_missed_target():
    assert violations(_report()) == []
    r = _report(best={"stiffness_n_per_m": 3400.0, "kp": 110.0, "ki": 0.0, "kd": 0.2},
                zero_rms_cli_check_nm=0.49, end_timing_0p11_pct=48.0)
    assert violations(r) == ["spring", "kp", "ki_kd_zero", "zero", "end"]
    # fewer violations rank first, whatever the soft score
    assert rank(_report(within_at_best_nm=0.75)) < rank(_report(fuse_trips_0p11=1))


def test_the_committed_values_lie_in_the_searched_box():
    values = {"gain_scale": D.GAIN_SCALE, "motor_delay_s": D.MOTOR_DELAY_S, "motor_tau_s": D.MOTOR_TAU_S,
              "cable_stiffness_n_per_m": D.CABLE_STIFFNESS_N_PER_M, "sheath_mu_wrap": D.SHEATH_MU_WRAP,
              "tissue_stiffness_n_per_m": D.TISSUE_STIFFNESS_N_PER_M,
              "tissue_stiffening_n_per_m2": D.TISSUE_STIFFENING_N_PER_M2,
              "creep_stiffness_n_per_m": D.CREEP_STIFFNESS_N_PER_M, "creep_time_s": D.CREEP_TIME_S,
              "load_cell_noise_n": D.LOAD_CELL_NOISE_N}
    assert set(values) == set(BOX)
    for name, (lo, hi, _) in BOX.items():
        assert lo <= values[name] <= hi, name


def test_twin_motor_step_response_has_the_calibrated_delay_and_lag():
    # A small velocity step (below the acceleration limit) through the twin's motor: it must
    # start moving after the calibrated transport delay (19.6 ms, docs/tuning.md, on the 1 ms
    # tick: 20 ms) and reach 63 % of the step one calibrated lag (20.3 ms) later.
    import numpy as np

    from hipexo.twin import actuator as A
    from hipexo.twin.config import TwinConfig

    cfg = TwinConfig()
    p = A.actuator_params(cfg)
    state, line = A.new_actuator(p, np.zeros(2), np.full(2, 20.0))
    step = 0.002  # m/s: 2 mm/s within one tick is far below the acceleration limit
    v = []
    for _ in range(200):
        A.actuator_step(np.full(2, step), p, state, line)
        v.append(state[0, A.V_M])
    v = np.array(v)
    delay_ms = int(np.argmax(v > 0))  # steps are 1 ms; step k has run k + 1 ticks
    assert delay_ms == round(0.0196 / cfg.dt_s)
    k63 = int(np.argmax(v >= (1 - math.exp(-1)) * step))
    assert (k63 - delay_ms + 1) * cfg.dt_s == pytest.approx(0.0203, abs=1.5e-3)
