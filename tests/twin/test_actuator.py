import math

import numpy as np
import pytest

from hipexo.twin import actuator as A
from hipexo.twin.config import TwinConfig

# The seed twin: linear elements in series, no sheath friction, no creep.
LINEAR = dict(tissue_stiffening_n_per_m2=0.0, sheath_mu_wrap=0.0, creep_stiffness_n_per_m=math.inf,
              cable_stiffness_n_per_m=60000.0, tissue_stiffness_n_per_m=15000.0)


def _motor(force_n=10.0, **kw):
    cfg = TwinConfig(**kw)
    p = A.actuator_params(cfg)
    state, delay = A.new_actuator(p, np.zeros(2), np.full(2, force_n))
    return cfg, p, state, delay


def test_series_stiffness_by_hand():
    cfg = TwinConfig(spring_stiffness_n_per_m=4438, cable_stiffness_n_per_m=60000,
                     tissue_stiffness_n_per_m=15000)
    assert cfg.k_eff_n_per_m == pytest.approx(1 / (1 / 4438 + 1 / 60000 + 1 / 15000))
    assert cfg.k_eff_n_per_m == pytest.approx(3239.81, abs=0.01)


def test_linear_cable_force_and_slack():
    cfg, p, state, _ = _motor(**LINEAR)
    k = cfg.k_eff_n_per_m
    assert A.cable_update(0, 0.0, p, state) == pytest.approx(10.0)
    # hip flexion of 0.1 rad lengthens the path by r theta = 1 cm: +k x 0.01
    assert A.cable_update(0, 0.1, p, state) == pytest.approx(10.0 + k * 0.01)
    assert A.motor_side_force(0, p, state) == pytest.approx(10.0 + k * 0.01)
    # extension beyond the slack point: no compression, anywhere in the cable
    assert A.cable_update(0, -0.1, p, state) == 0.0
    assert A.motor_side_force(0, p, state) == 0.0
    assert A.cable_update(0, 0.0, p, state) == pytest.approx(10.0)  # and back, elastic


def test_stiffening_interface_by_hand():
    # F = k u + a u^2 / 2 in series with the spring: stretch 2F / (k + sqrt(k^2 + 2 a F)) + F / k_s
    cfg, p, state, _ = _motor(force_n=0.0, **(LINEAR | dict(tissue_stiffness_n_per_m=1000.0,
                                                            tissue_stiffening_n_per_m2=30000.0)))
    k_t, a, k_s = 1000.0, 30000.0, cfg.spring_stiffness_n_per_m
    for f in (5.0, 40.0, 80.0):
        u = (-k_t + math.sqrt(k_t**2 + 2 * a * f)) / a  # root of a u^2 / 2 + k_t u - F = 0
        assert A.exo_stretch(f, p) == pytest.approx(u + f / k_s, rel=1e-12)
    # the tension found from a total stretch inverts it (cable compliance included)
    x_c0 = state[0, A.X_C]
    for f in (5.0, 40.0, 80.0):
        state[0, A.X_M] = x_c0 + A.exo_stretch(f, p) + f / cfg.cable_stiffness_n_per_m
        assert A.cable_update(0, 0.0, p, state) == pytest.approx(f, rel=1e-9)
    # stiffer at higher tension: dF/du = sqrt(k_t^2 + 2 a F) = 1000 N/m at 0, 2408 at 80 N
    assert math.sqrt(k_t**2 + 2 * a * 80.0) == pytest.approx(2408.3, abs=0.1)


def test_capstan_friction_band():
    # pulled in, the motor side carries exp(mu) times the wearer's end; reversed, the cable
    # sticks until the motor side has dropped to exp(-mu) times it: a band of motor travel
    # F_e (exp(mu) - exp(-mu)) / k_cable, then it slides out
    mu, k_c = 0.5, 20000.0
    cfg, p, state, _ = _motor(force_n=20.0, **(LINEAR | dict(sheath_mu_wrap=mu, cable_stiffness_n_per_m=k_c)))
    k_exo = 1.0 / (1.0 / cfg.spring_stiffness_n_per_m + 1.0 / cfg.tissue_stiffness_n_per_m)
    state[0, A.X_M] += 0.005  # reel in 5 mm
    f_e = A.cable_update(0, 0.0, p, state)
    f_m = A.motor_side_force(0, p, state)
    assert f_m == pytest.approx(math.exp(mu) * f_e, rel=1e-9)
    # from the balanced 20 N, the 5 mm (more than the 0.65 mm band) end on the capstan edge:
    # 20 / k_c + 20 / k_exo + 0.005 = F (e^mu / k_c + 1 / k_exo)
    expected = (20.0 / k_c + 20.0 / k_exo + 0.005) / (math.exp(mu) / k_c + 1.0 / k_exo)
    assert f_e == pytest.approx(expected, rel=1e-9)
    band = f_e * (math.exp(mu) - math.exp(-mu)) / k_c
    x_stick = state[0, A.X_M]
    for frac in (0.2, 0.6, 0.99):  # inside the band the wearer's end does not move
        state[0, A.X_M] = x_stick - frac * band
        assert A.cable_update(0, 0.0, p, state) == pytest.approx(f_e, rel=1e-9)
    state[0, A.X_M] = x_stick - 1.2 * band  # beyond it, it slides towards the wearer
    f_out = A.cable_update(0, 0.0, p, state)
    assert f_out < f_e
    assert A.motor_side_force(0, p, state) == pytest.approx(math.exp(-mu) * f_out, rel=1e-9)
    # idempotent (to rounding): the same inputs settle to the same state
    before = state.copy()
    assert A.cable_update(0, 0.0, p, state) == pytest.approx(f_out, rel=1e-12)
    np.testing.assert_allclose(state, before, rtol=1e-12)


def test_interface_creep_relaxes_the_tension():
    # motor and hip held: elastic k_e in series with creep k_v y + c dy/dt = F relaxes from
    # F0 to F0 k_v / (k_e + k_v); the explicit tick update is the exact discrete recursion
    # y' = y + (dt / tau) (F / k_v - y)
    k_v, tau = 3000.0, 0.2
    cfg, p, state, delay = _motor(force_n=50.0, **(LINEAR | dict(creep_stiffness_n_per_m=k_v, creep_time_s=tau)))
    k_e = cfg.k_eff_n_per_m
    f, y = [], 0.0
    alpha = cfg.dt_s / tau
    for _ in range(3000):
        f.append(A.cable_update(0, 0.0, p, state))
        A.actuator_step(np.zeros(2), p, state, delay)
        y = y + alpha * (f[-1] / k_v - y)
        assert state[0, A.Y_CREEP] == pytest.approx(y, rel=1e-9, abs=1e-15)
    f = np.array(f)
    assert f[0] == pytest.approx(50.0)
    assert f[-1] == pytest.approx(50.0 * k_v / (k_e + k_v), rel=1e-3)
    # time constant c / (k_e + k_v) = tau k_v / (k_e + k_v)
    t_63 = np.argmax(f - f[-1] < 0.368 * (f[0] - f[-1])) * cfg.dt_s
    assert t_63 == pytest.approx(tau * k_v / (k_e + k_v), rel=0.03)


def test_velocity_servo_delay_and_first_order_lag():
    cfg, p, state, delay = _motor(a_max_m_per_s2=1e6)
    cmd = np.array([0.1, 0.0])
    v = []
    for _ in range(120):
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
    cfg, p, state, delay = _motor(motor_tau_s=0.010, motor_delay_s=0.003)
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
    np.testing.assert_allclose(v[3:6, 0], [0.04, 0.08, 0.12], rtol=1e-12)


def test_position_integrates_velocity():
    cfg, p, state, delay = _motor(motor_delay_s=0.0, a_max_m_per_s2=1e6)
    x0 = state[0, A.X_M]
    for _ in range(1000):
        A.actuator_step(np.array([0.2, 0.0]), p, state, delay)
    # after 1 s at 0.2 m/s, minus the lag's lost distance 0.2 tau_v (first-order response)
    assert state[0, A.X_M] - x0 == pytest.approx(0.2 * (1.0 - cfg.motor_tau_s), rel=1e-3)
    assert not np.isnan(state).any()
