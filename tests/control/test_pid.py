import math

import numpy as np
import pytest

from hipexo.control.pid import lowpass_alpha, pid_step


def test_p_only_on_first_order_plant_matches_closed_form():
    # plant tau_p y' = K u - y, controller u = Kp (r - y):
    # y(t) = y_ss (1 - exp(-t / tau_c)), y_ss = K Kp r / (1 + K Kp), tau_c = tau_p / (1 + K Kp)
    K, tau_p, kp, r, dt = 2.0, 0.05, 4.0, 10.0, 1e-5
    y, integ, filt = 0.0, 0.0, math.nan
    a = math.exp(-dt / tau_p)  # exact zero-order-hold step of the plant
    ts, ys = [], []
    for k in range(int(0.1 / dt)):
        u, integ, filt = pid_step(r - y, y, dt, kp, 0.0, 0.0, 1e9, 0.0, 30.0, integ, filt)
        y = a * y + (1 - a) * K * u
        ts.append((k + 1) * dt)
        ys.append(y)
    y_ss = K * kp * r / (1 + K * kp)
    tau_c = tau_p / (1 + K * kp)
    expected = y_ss * (1 - np.exp(-np.array(ts) / tau_c))
    assert np.max(np.abs(np.array(ys) - expected)) < 0.002 * y_ss


def test_output_clamp_and_integrator_clamp():
    v, integ, _ = pid_step(1000.0, 0.0, 1e-3, 1.0, 0.0, 0.0, 0.6, 0.0, 30.0, 0.0, math.nan)
    assert v == 0.6
    integ, filt = 0.0, math.nan
    for _ in range(100):
        v, integ, filt = pid_step(10.0, 0.0, 1e-3, 0.0, 2.0, 0.0, 0.6, 0.3, 30.0, integ, filt)
    # the integral of 10 N over 0.1 s is 1 N s, clamped at 0.3 N s -> 2 x 0.3 = 0.6 m/s
    assert integ == pytest.approx(0.3) and v == pytest.approx(0.6)


def test_derivative_acts_on_the_30hz_filtered_measurement():
    dt = 1e-3
    _, _, filt = pid_step(0.0, 0.0, dt, 0.0, 0.0, 1.0, 1e9, 0.0, 30.0, 0.0, math.nan)
    # a 10 N measurement step: filter moves by alpha x 10, derivative = that / dt, sign minus
    v, _, filt2 = pid_step(0.0, 10.0, dt, 0.0, 0.0, 1.0, 1e9, 0.0, 30.0, 0.0, filt)
    alpha = dt / (dt + 1 / (2 * math.pi * 30.0))
    assert lowpass_alpha(dt, 30.0) == pytest.approx(alpha)
    assert filt2 == pytest.approx(10 * alpha)
    assert v == pytest.approx(-10 * alpha / dt)
