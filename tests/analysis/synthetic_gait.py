"""Synthetic bilateral gait with a known COM trajectory (the truth for ILM and event tests).

COM (belt frame): x' = v0 + C cos(2w(t - t1)), y = -A cos(2w(t - t0)), w = 2 pi / T, so the
COM is lowest in mid double support. Total GRF = m (a + g). It is shared between the legs by
smooth weights (right stance 0-62 % of the stride, left 50-112 %), plus an internal fore-aft
force pair +-h(t) during double support (leading leg brakes, trailing leg pushes), which
changes each limb's power but not the total force.
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import GRAVITY_M_PER_S2 as G

T = 1.1  # stride time, s
M = 70.0  # kg
V0 = 1.25  # belt speed, m/s
A = 0.02  # vertical COM amplitude, m
C = 0.08  # fore-aft velocity amplitude, m/s
T0 = 0.06 * T  # COM lowest (mid double support)
T1 = 0.03 * T  # fore-aft speed highest
DS = 0.12 * T  # double-support duration
H1 = 120.0  # internal fore-aft force, first double support (right leading), N
H2 = 90.0  # second double support (right trailing), N
W = 2 * np.pi / T


def weight_right(t):
    tau = np.mod(t, T)
    w = np.zeros_like(tau)
    a = tau < DS
    w[a] = np.sin(np.pi * tau[a] / (2 * DS)) ** 2
    w[(tau >= DS) & (tau < 0.5 * T)] = 1.0
    b = (tau >= 0.5 * T) & (tau < 0.5 * T + DS)
    w[b] = np.cos(np.pi * (tau[b] - 0.5 * T) / (2 * DS)) ** 2
    return w


def internal_force(t):
    tau = np.mod(t, T)
    h = np.zeros_like(tau)
    a = tau < DS
    h[a] = -H1 * np.sin(np.pi * tau[a] / DS) ** 2
    b = (tau >= 0.5 * T) & (tau < 0.5 * T + DS)
    h[b] = H2 * np.sin(np.pi * (tau[b] - 0.5 * T) / DS) ** 2
    return h


def com_velocity(t):
    """Belt-frame COM velocity (n, 3)."""
    vx = V0 + C * np.cos(2 * W * (t - T1))
    vy = 2 * W * A * np.sin(2 * W * (t - T0))
    return np.column_stack([vx, vy, np.zeros_like(t)])


def total_force(t):
    ax = -2 * W * C * np.sin(2 * W * (t - T1))
    ay = 4 * W**2 * A * np.cos(2 * W * (t - T0))
    return np.column_stack([M * ax, M * (G + ay), np.zeros_like(t)])


def leg_forces(t):
    """(F_right, F_left), each (n, 3), N."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    f = total_force(t)
    w = weight_right(t)[:, None]
    h = internal_force(t)
    fr = w * f
    fl = (1 - w) * f
    fr[:, 0] += h
    fl[:, 0] -= h
    return fr, fl


def right_power(t):
    fr, _ = leg_forces(t)
    return np.einsum("ij,ij->i", fr, com_velocity(np.atleast_1d(t)))


def left_power(t):
    _, fl = leg_forces(t)
    return np.einsum("ij,ij->i", fl, com_velocity(np.atleast_1d(t)))
