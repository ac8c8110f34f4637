"""Actuator and cable physics of the twin, one njit step per control tick (SI units).

Per leg:
- motor: velocity servo. The command reaches the servo after a transport delay T_d (whole
  ticks); the servo follows it with a first-order lag tau_v (exact discretisation), its
  velocity change per tick limited by a_max dt and its velocity by v_max.
- cable path: motor cable position x_m (positive = reeled in) plus the path elongation of hip
  flexion x_h = r theta; tension through the series compliance of spring, cable and soft
  tissue, 1/k_eff = 1/k_spring + 1/k_cable + 1/k_tissue, with slack below zero length:
  F = k_eff max(0, x_m + r theta - L0). The elements are massless, so F is algebraic.
- load cell: F + bias + white noise, sampled each tick (the caller adds the noise).

The twin's state lives in arrays like the controller's: `act_params` (N_ACT_PARAMS,),
`act_state` (2, N_ACT_STATE) and the delay line `delay_line` (2, MAX_DELAY_TICKS).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hipexo.twin.config import TwinConfig

A_K_EFF = 0  # N/m
A_LEVER = 1  # m
A_L0 = 2  # m
A_LAG = 3  # 1 - exp(-dt / tau_v)
A_DELAY = 4  # ticks
A_V_MAX = 5
A_DV_MAX = 6  # a_max dt, m/s per tick
A_DT = 7
N_ACT_PARAMS = 8

X_M = 0  # motor cable position, m
V_M = 1  # motor velocity, m/s
D_POS = 2  # write index of the delay line
N_ACT_STATE = 3

MAX_DELAY_TICKS = 128


def actuator_params(cfg: TwinConfig) -> np.ndarray:
    """The flat parameter array of `actuator_step` from a `TwinConfig`."""
    p = np.zeros(N_ACT_PARAMS)
    p[A_K_EFF] = cfg.k_eff_n_per_m
    p[A_LEVER] = cfg.lever_arm_m
    p[A_L0] = 0.0
    p[A_LAG] = 1.0 - math.exp(-cfg.dt_s / cfg.motor_tau_s)
    delay = int(round(cfg.motor_delay_s / cfg.dt_s))
    if delay >= MAX_DELAY_TICKS:
        raise ValueError(f"motor delay {cfg.motor_delay_s} s exceeds {MAX_DELAY_TICKS} ticks")
    p[A_DELAY] = delay
    p[A_V_MAX] = cfg.v_max_m_per_s
    p[A_DV_MAX] = cfg.a_max_m_per_s2 * cfg.dt_s
    p[A_DT] = cfg.dt_s
    return p


def new_actuator(
    act_params: np.ndarray, hip_angle_rad: np.ndarray, force_n: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(act_state, delay_line) at rest with cable tension `force_n` (2,) at `hip_angle_rad`."""
    state = np.zeros((2, N_ACT_STATE))
    k, r, l0 = act_params[A_K_EFF], act_params[A_LEVER], act_params[A_L0]
    state[:, X_M] = np.asarray(force_n, dtype=float) / k + l0 - r * np.asarray(hip_angle_rad)
    return state, np.zeros((2, MAX_DELAY_TICKS))


@njit(cache=True, error_model="numpy")
def cable_force(x_m: float, theta_rad: float, act_params) -> float:
    """True cable tension, N: k_eff max(0, x_m + r theta - L0)."""
    stretch = x_m + act_params[A_LEVER] * theta_rad - act_params[A_L0]
    return act_params[A_K_EFF] * max(0.0, stretch)


@njit(cache=True, error_model="numpy", inline="always")
def actuator_step(v_cmd, act_params, act_state, delay_line) -> None:
    """Advance both motors by one tick under velocity commands `v_cmd` (2,), m/s."""
    delay = int(act_params[A_DELAY])
    for i in range(2):
        pos = int(act_state[i, D_POS])
        cmd = v_cmd[i]
        if not math.isfinite(cmd):  # a broken command stops the motor
            cmd = 0.0
        delay_line[i, pos] = cmd
        v_ref = delay_line[i, (pos - delay) % MAX_DELAY_TICKS]
        act_state[i, D_POS] = (pos + 1) % MAX_DELAY_TICKS
        v_max = act_params[A_V_MAX]
        v_ref = min(max(v_ref, -v_max), v_max)
        v = act_state[i, V_M]
        dv = act_params[A_LAG] * (v_ref - v)
        dv_max = act_params[A_DV_MAX]
        dv = min(max(dv, -dv_max), dv_max)
        v_new = min(max(v + dv, -v_max), v_max)
        # trapezoidal position update: exact for a velocity that ramps over the tick
        act_state[i, X_M] += 0.5 * (v + v_new) * act_params[A_DT]
        act_state[i, V_M] = v_new
