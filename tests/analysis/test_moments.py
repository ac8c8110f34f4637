"""Exo torque, biological hip moment signs, joint power against closed forms."""

import numpy as np
import pytest

from hipexo.analysis.moments import (
    biological_hip_moment,
    exo_torque_nm,
    joint_power_w,
    mean_positive,
    total_extension_moment_nm,
)
from hipexo.errors import InputError


def test_exo_torque_is_force_times_ten_centimetres():
    np.testing.assert_allclose(exo_torque_nm(np.array([0.0, 50.0, 120.0])), [0.0, 5.0, 12.0])


def test_biological_moment_sign_convention():
    # OpenSim: -60 Nm hip_flexion moment = 60 Nm extension; the exo gives 100 N x 0.1 m = 10 Nm.
    flex = np.array([-60.0, 20.0, 0.0])
    force = np.array([100.0, 0.0, 30.0])
    np.testing.assert_allclose(total_extension_moment_nm(flex), [60.0, -20.0, 0.0])
    np.testing.assert_allclose(biological_hip_moment(flex, force), [50.0, -20.0, -3.0])
    np.testing.assert_allclose(biological_hip_moment(flex), [60.0, -20.0, 0.0])
    with pytest.raises(InputError, match="shape"):
        biological_hip_moment(flex, force[:2])


def test_joint_power_against_the_closed_form():
    t = np.linspace(0, 2, 2001)
    w = 2 * np.pi / 1.1
    angle = 0.4 * np.sin(w * t)
    moment = 30 * np.cos(w * t + 0.3)
    exact = moment * 0.4 * w * np.cos(w * t)
    np.testing.assert_allclose(joint_power_w(t, moment, angle), exact, rtol=0, atol=1e-4 * np.abs(exact).max())
    with pytest.raises(InputError, match="samples"):
        joint_power_w(t, moment, angle[:-1])


def test_mean_positive():
    curves = np.array([[1.0, -2.0, 3.0, 0.0], [-1.0, -1.0, -1.0, -1.0]])
    np.testing.assert_allclose(mean_positive(curves), [2.0, 0.0])
