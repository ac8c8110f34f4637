"""PID on the cable-force error, output = motor (cable) velocity command (DESIGN §4).

    e = F_des - F_meas
    v = Kp e + Ki integral(e dt) - Kd d(F_filt)/dt,   clamped to +-v_max

Derivative on the measurement, not the error (no derivative kick when F_des jumps), after a
first-order 30 Hz low-pass that keeps the 0.5 N load-cell noise from reaching the motor. The
integrator is clamped to +-i_max (N s) and reset by the caller whenever assistance is off.

Units. The gains arrive here in SI: Kp in m/s per N, Ki in m/s per (N s), Kd in m/s per (N/s).
The user-facing gains (`ControllerConfig.kp` ...) are in the device's units, as on the
HuMoTech/Simulink panel; SI gain = `gain_scale` x device gain, one documented scale for all
three (`hipexo.control.config`).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def lowpass_alpha(dt_s: float, cutoff_hz: float) -> float:
    """Smoothing factor of a first-order low-pass (backward Euler) with cutoff `cutoff_hz`."""
    rc = 1.0 / (2.0 * math.pi * cutoff_hz)
    return dt_s / (dt_s + rc)


@njit(cache=True, error_model="numpy")
def pid_step(
    error_n: float,
    measured_n: float,
    dt_s: float,
    kp: float,
    ki: float,
    kd: float,
    v_max: float,
    i_max: float,
    cutoff_hz: float,
    integ: float,
    filt: float,
):
    """One PID update (scalars in and out, for speed).

    `integ` is the error integral so far, N s; `filt` the low-passed measurement of the last
    tick, N (NaN on the first tick: the filter starts at the measurement, no derivative kick).
    Returns (velocity command m/s, new integ, new filt).
    """
    if math.isnan(filt):
        d_meas = 0.0
        filt_new = measured_n
    else:
        filt_new = filt + lowpass_alpha(dt_s, cutoff_hz) * (measured_n - filt)
        d_meas = (filt_new - filt) / dt_s
    integ = min(max(integ + error_n * dt_s, -i_max), i_max)
    v = kp * error_n + ki * integ - kd * d_meas
    if not math.isfinite(v):  # min/max pass NaN through: a NaN must never reach the motor
        return 0.0, 0.0 if math.isnan(integ) else integ, filt_new
    return min(max(v, -v_max), v_max), integ, filt_new
