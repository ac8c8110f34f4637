import numpy as np
import pytest

from hipexo.twin import actuator as A
from hipexo.twin.config import TwinConfig


def _motor(**kw):
    cfg = TwinConfig(**kw)
    p = A.actuator_params(cfg)
    state, delay = A.new_actuator(p, np.zeros(2), np.full(2, 10.0))
    return cfg, p, state, delay


def test_series_stiffness_by_hand():
    cfg = TwinConfig(spring_stiffness_n_per_m=4438, cable_stiffness_n_per_m=60000,
                     tissue_stiffness_n_per_m=15000)
    assert cfg.k_eff_n_per_m == pytest.approx(1 / (1 / 4438 + 1 / 60000 + 1 / 15000))
    assert cfg.k_eff_n_per_m == pytest.approx(3239.81, abs=0.01)


def test_cable_force_and_slack():
    _, p, state, _ = _motor()
    k = p[A.A_K_EFF]
    assert A.cable_force(state[0, A.X_M], 0.0, p) == pytest.approx(10.0)
    # hip flexion of 0.1 rad lengthens the path by r theta = 1 cm: +k x 0.01
    assert A.cable_force(state[0, A.X_M], 0.1, p) == pytest.approx(10.0 + k * 0.01)
    # extension beyond the slack point: no compression
    assert A.cable_force(state[0, A.X_M], -0.1, p) == 0.0


def test_velocity_servo_delay_and_first_order_lag():
    cfg, p, state, delay = _motor(a_max_m_per_s2=1e6)
    cmd = np.array([0.1, 0.0])
    v = []
    for _ in range(60):
        A.actuator_step(cmd, p, state, delay)
        v.append(state[0, A.V_M])
    d = round(cfg.motor_delay_s / cfg.dt_s)
    v = np.array(v)
    assert np.all(v[:d] == 0.0)  # nothing moves during the transport delay
    n = np.arange(1, len(v) - d + 1)
    expected = 0.1 * (1 - np.exp(-n * cfg.dt_s / cfg.motor_tau_s))  # exact at the ticks
    np.testing.assert_allclose(v[d:], expected, rtol=1e-9)
    assert state[1, A.V_M] == 0.0


def test_acceleration_and_velocity_limits():
    cfg, p, state, delay = _motor()
    cmd = np.array([5.0, -5.0])
    v = []
    for _ in range(200):
        A.actuator_step(cmd, p, state, delay)
        v.append(state[:, A.V_M].copy())
    v = np.array(v)
    assert np.max(np.abs(np.diff(v[:, 0]))) <= cfg.a_max_m_per_s2 * cfg.dt_s + 1e-12
    assert np.max(np.abs(v)) <= cfg.v_max_m_per_s
    assert v[-1, 0] == pytest.approx(cfg.v_max_m_per_s, abs=1e-6)
    assert v[-1, 1] == pytest.approx(-cfg.v_max_m_per_s, abs=1e-6)
    # right after the 3 ms delay the lag asks for 0.095 x 0.6 = 0.057 m/s per tick: the
    # 40 m/s^2 limit (0.04 m/s per tick) holds it to a straight ramp
    d = round(cfg.motor_delay_s / cfg.dt_s)
    np.testing.assert_allclose(v[d : d + 3, 0], [0.04, 0.08, 0.12], rtol=1e-12)


def test_position_integrates_velocity():
    _, p, state, delay = _motor(motor_delay_s=0.0, a_max_m_per_s2=1e6)
    x0 = state[0, A.X_M]
    for _ in range(1000):
        A.actuator_step(np.array([0.2, 0.0]), p, state, delay)
    # after 1 s at 0.2 m/s, minus the lag's lost distance 0.2 tau_v (first-order response)
    assert state[0, A.X_M] - x0 == pytest.approx(0.2 * (1.0 - 0.010), rel=1e-3)
    assert A.actuator_step is not None
    assert not np.isnan(state).any()
