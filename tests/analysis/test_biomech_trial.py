"""The trial pipeline's hip moment and power against closed forms, and the modules' examples."""

import doctest
import importlib

import numpy as np
import pytest
import synthetic_gait as gait  # tests/analysis helper (the analytic truth)

from hipexo.analysis.biomech import analyse_trial
from hipexo.errors import InputError

T_S = np.arange(0, 8 * gait.T, 0.001)
F_R, F_L = gait.leg_forces(T_S)
W = 2 * np.pi / gait.T


def test_biological_hip_moment_and_power_per_stride():
    t_id = T_S[::5]  # 200 Hz inverse dynamics
    m_flex = -30 * np.sin(W * t_id)  # OpenSim flexion-positive moment
    q = 0.35 * np.cos(W * t_id)  # hip flexion angle, rad
    force = 40 * (1 + np.sin(W * T_S))  # load cell, N
    res = analyse_trial(T_S, F_R, F_L, cutoff_hz=None, hip_flexion_moment_nm=(t_id, {"r": m_flex, "l": m_flex}),
                        exo_force_n=(T_S, {"r": force, "l": force}), hip_flexion_angle_rad=(t_id, {"r": q, "l": q}))
    leg = res.legs["r"]
    tk = leg.heel_strikes_s[:-1, None] + gait.T * np.linspace(0, 1, 101)  # stride sample times
    bio = 30 * np.sin(W * tk) - 4 * (1 + np.sin(W * tk))
    np.testing.assert_allclose(leg.curves["hip_bio_moment_nm"], bio, atol=2e-3 * 30)
    np.testing.assert_allclose(leg.curves["exo_torque_nm"], 4 * (1 + np.sin(W * tk)), atol=1e-6)
    omega_ext = 0.35 * W * np.sin(W * tk)  # -d(flexion)/dt
    np.testing.assert_allclose(leg.curves["hip_bio_power_w"], bio * omega_ext, atol=5e-3 * np.abs(bio * omega_ext).max())
    assert res.summary()["hip_bio_moment_mean_nm_per_kg_per_leg"]["r"] == pytest.approx(
        np.mean([b[b > 0].mean() for b in bio]) / gait.M, rel=2e-3)


def test_pipeline_input_errors():
    with pytest.raises(InputError, match="left GRF must be"):
        analyse_trial(T_S, F_R, F_L[:-1])
    with pytest.raises(InputError, match="no complete stride for the right leg"):
        analyse_trial(T_S, F_R * 0, F_L)
    with pytest.raises(InputError, match="hip moment \\(r\\) has"):
        analyse_trial(T_S, F_R, F_L, hip_flexion_moment_nm=(T_S, {"r": T_S[:-1], "l": T_S}))
    with pytest.raises(InputError, match="only together with hip moments"):
        analyse_trial(T_S, F_R, F_L, hip_flexion_angle_rad=(T_S, {"r": T_S, "l": T_S}))


@pytest.mark.parametrize("name", ["io.opensim_files", "analysis.filtering", "analysis.events",
                                  "analysis.strides", "analysis.moments"])
def test_docstring_examples(name):
    module = importlib.import_module(f"hipexo.{name}")
    failed, attempted = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert attempted > 0 and failed == 0
