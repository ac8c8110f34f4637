"""Cross-checks between signals: what one sensor alone cannot show (docs/control.md).

Each check of `hipexo.control.safety` judges one signal. A load cell frozen at a plausible
value, or reading a fraction of the true force, passes all of them while the force loop reels
cable in at full speed; GRF channels swapped at setup give a perfect-looking stride phase half
a stride late. So, per leg and tick:

- **Chain model.** From the motor's encoder x_m and the hip angle theta alone, the series chain
  of `hipexo.control.chain` (the twin's own equations: cable, sheath friction, spring, wearer
  interface, creep; the creep driven by the predicted force, never the measured one) predicts
  the tension the load cell must read. Its cable-length offset L0 (unknown on a real rig:
  donning, straps) is set from the first taut, lightly loaded reading and then follows the load
  cell slowly and at a bounded rate (`CROSSCHECK_OFFSET_*`), so slow drift the model misses is
  absorbed while a lying sensor, which makes the motor move hundreds of mm/s, is not.
  |measured - predicted| > abs + rel x predicted for `crosscheck_ticks` ticks in a row latches
  `FORCE_MISMATCH`. A gain error shows as well as a freeze: 0.3 x the true force leaves a
  residual of 0.7 x it.
- **Command without answer.** The command at `SATURATION_FRACTION` of the motor's limit, reeling
  in, while the stretch (motor travel + r theta) grows by `SATURATION_TRAVEL_M` and the measured
  force rises by less than `SATURATION_RISE_N`: `FORCE_UNANSWERED`, whatever the model (before
  the model has started, r x `SATURATION_SLACK_HIP_RANGE_DEG` more: the slack a motor held still
  while the hip moved leaves).
- **Frozen reading.** `FREEZE_SAMPLES` fresh samples bit for bit equal while the chain's
  stretch moved by `FREEZE_TRAVEL_M`: `FORCE_MISMATCH` at once, without waiting for the
  residual to grow (the motor needs its transport delay before anything changes).
- **Encoder.** A motor position or velocity that is not finite: `SENSOR_ENCODER`.
- **Wiring before arming.** At a leg's heel strike its hip is near its most flexed, the other
  hip near its most extended (Winter 1991). Each heel strike is placed in the hip's range over
  the stride it ends, q = (theta - min) / (max - min); `WIRING_Q_MIN` or more is a good one.
  Assistance arms only after N good ones in a row; N bad ones in a row latch `WIRING_SWAPPED`
  (each belt's heel strikes at the other hip's flexion: the GRF channels are exchanged) or
  `WIRING_HIP` (a hip angle of the wrong sign, one that does not move, or one mislabelled GRF).
- **Torque step limit.** The desired torque changes per tick by at most `torque_step_factor` x
  the profile's own steepest slope plus its fades: a heel strike earlier than the estimate
  resets the phase, and the step to the new phase's torque is spread over a few ticks.

Helpers take scalars and the state arrays, like the rest of the tick; all are inlined.
"""

from __future__ import annotations

import math

from numba import njit

from hipexo.control import safety
from hipexo.control import state as S
from hipexo.control.chain import creep, exo_stretch_m, settle


@njit(cache=True, error_model="numpy", inline="always")
def chain_step(i, f_meas, theta, x_m, params, legs):
    """Advance leg `i`'s chain model by one tick; the predicted load-cell force, N (NaN while
    the model has not started: the load cell has not yet read a taut, lightly loaded cable)."""
    lever = params[S.P_LEVER_M]
    k_s, k_t, a = params[S.P_CH_K_SPRING], params[S.P_CH_K_TISSUE], params[S.P_CH_STIFFEN]
    k_c, k_cr = params[S.P_CH_K_CABLE], params[S.P_CH_CREEP_K]
    l0 = legs[i, S.L_OB_L0]
    if math.isnan(l0):
        # Until it starts, the interface's creep follows the load cell: a cable found loaded
        # (a motor held still while the hip flexed) has crept, and a model started with no creep
        # would take the creep's recovery for a short cable, tens of mm. Once it has started,
        # the prediction drives the creep, never the measurement.
        if k_cr < 1e12:
            legs[i, S.L_OB_Y] = creep(legs[i, S.L_OB_Y], max(f_meas, 0.0),
                                      params[S.P_CH_CREEP_ALPHA], k_cr)
        f_max = params[S.P_XC_START_MAX_N]
        if not params[S.P_XC_TAUT_N] <= f_meas <= f_max:
            return math.nan
        # start balanced (motor side = wearer's end) at the measured tension
        legs[i, S.L_OB_XC] = x_m - f_meas / k_c
        # a command window that took up slack starts again at the taut cable: the slack it
        # reeled in carried no force, and the taut cable's allowance is the shorter one
        legs[i, S.L_SAT_X0] = math.nan
        l0 = (legs[i, S.L_OB_XC] + lever * theta - legs[i, S.L_OB_Y]
              - exo_stretch_m(f_meas, k_s, k_t, a))
    y = legs[i, S.L_OB_Y]
    f_pred, x_c = settle(x_m, legs[i, S.L_OB_XC], lever * theta - l0 - y, k_c,
                         params[S.P_CH_CAPSTAN], params[S.P_CH_KL_STUCK], params[S.P_CH_KL_IN],
                         params[S.P_CH_KL_OUT], k_t, a)
    legs[i, S.L_OB_XC] = x_c
    if k_cr < 1e12:
        legs[i, S.L_OB_Y] = creep(y, f_pred, params[S.P_CH_CREEP_ALPHA], k_cr)
    # the offset follows the load cell whenever it reads taut, slowly and at a bounded rate: the
    # offset that makes the model read f_meas now, with x_c and the creep as they are. Also
    # where the model says slack: creep from before the run, which no start can know, leaves
    # the model slack under a taut cable, and only the offset can take it up.
    taut = params[S.P_XC_TAUT_N]
    if f_meas >= taut:
        implied = x_c + lever * theta - y - exo_stretch_m(f_meas, k_s, k_t, a)
        step = params[S.P_XC_ADAPT_ALPHA] * (implied - l0)
        rate = params[S.P_XC_ADAPT_RATE_M]
        l0 += min(max(step, -rate), rate)
    legs[i, S.L_OB_L0] = l0
    return f_pred


@njit(cache=True, error_model="numpy", inline="always")
def mismatch_step(i, f_meas, f_pred, params, legs) -> bool:
    """True once |measured - predicted| has exceeded the tolerance `crosscheck_ticks` ticks in
    a row (NaN prediction: not started, no count)."""
    if math.isnan(f_pred):
        legs[i, S.L_XC_RUN] = 0.0
        return False
    tol = params[S.P_XC_ABS_N] + params[S.P_XC_REL] * max(f_pred, 0.0)
    if abs(f_meas - f_pred) > tol:
        legs[i, S.L_XC_RUN] += 1.0
    else:
        legs[i, S.L_XC_RUN] = 0.0
    return legs[i, S.L_XC_RUN] >= params[S.P_XC_TICKS]


@njit(cache=True, error_model="numpy", inline="always")
def unanswered_step(i, v_prev, f_meas, theta, x_m, params, legs) -> bool:
    """True when the last command sat at its limit, reeling in, while the chain's stretch grew
    by the travel limit and the measured force did not answer."""
    if not v_prev >= params[S.P_SAT_FRAC] * params[S.P_V_MAX]:
        legs[i, S.L_SAT_X0] = math.nan
        return False
    stretch = x_m + params[S.P_LEVER_M] * theta
    if math.isnan(legs[i, S.L_SAT_X0]):
        legs[i, S.L_SAT_X0] = stretch
        legs[i, S.L_SAT_F0] = f_meas
        return False
    travel = params[S.P_SAT_TRAVEL_M]
    # the model has not started (no taut, lightly loaded reading yet): room for the slack the
    # hip can make
    if math.isnan(legs[i, S.L_OB_L0]):
        travel += params[S.P_SAT_SLACK_M]
    return (stretch - legs[i, S.L_SAT_X0] >= travel
            and not f_meas - legs[i, S.L_SAT_F0] >= params[S.P_SAT_RISE_N])


@njit(cache=True, error_model="numpy", inline="always")
def frozen_step(i, f_meas, fresh, theta, x_m, params, legs) -> bool:
    """True when `P_FRZ_TICKS` fresh samples in a row read bit for bit the same while the
    chain's stretch moved by `P_FRZ_TRAVEL_M` or more: a live load cell's noise (~1 N) and the
    force the stretch makes change every reading; a frozen amplifier or a stuck ADC code do not."""
    if not fresh:
        return False
    stretch = x_m + params[S.P_LEVER_M] * theta
    if f_meas != legs[i, S.L_FRZ_VAL]:  # also the first (NaN) value
        legs[i, S.L_FRZ_VAL] = f_meas
        legs[i, S.L_FRZ_N] = 1.0
        legs[i, S.L_FRZ_S0] = stretch
        return False
    legs[i, S.L_FRZ_N] += 1.0
    return (legs[i, S.L_FRZ_N] >= params[S.P_FRZ_TICKS]
            and abs(stretch - legs[i, S.L_FRZ_S0]) >= params[S.P_FRZ_TRAVEL_M])


@njit(cache=True, error_model="numpy", inline="always")
def wiring_step(i, theta_i, theta_j, heel_strike, locked, params, legs) -> int:
    """Leg `i`'s wiring check, every tick: the hip's range since its last heel strike, and at a
    heel strike (`heel_strike`) where it lies in that range. `locked`: armed once, no more
    checks. Returns WIRING_SWAPPED / WIRING_HIP once N bad heel strikes ran in a row, else NONE."""
    lo, hi = legs[i, S.L_TH_MIN], legs[i, S.L_TH_MAX]
    if not heel_strike:
        legs[i, S.L_TH_MIN] = theta_i if math.isnan(lo) else min(lo, theta_i)
        legs[i, S.L_TH_MAX] = theta_i if math.isnan(hi) else max(hi, theta_i)
        return safety.NONE
    legs[i, S.L_TH_MIN] = theta_i  # a new stride's window
    legs[i, S.L_TH_MAX] = theta_i
    # the first heel strike ends no whole stride; a locked check (armed) stays as it was
    if locked or legs[i, S.L_N_HS] < 2.0 or math.isnan(lo):
        return safety.NONE
    q_min = params[S.P_WIRE_Q_MIN]
    rng = hi - lo
    good = rng >= params[S.P_WIRE_MIN_RANGE_RAD] and (theta_i - lo) >= q_min * rng
    if good:
        legs[i, S.L_WIRE_GOOD] += 1.0
        legs[i, S.L_WIRE_BAD] = 0.0
        legs[i, S.L_WIRE_SWAP] = 0.0
        return safety.NONE
    legs[i, S.L_WIRE_GOOD] = 0.0
    legs[i, S.L_WIRE_BAD] += 1.0
    # the other hip's range since its own heel strike: at its flexion now = this belt is its
    lo_j, hi_j = legs[1 - i, S.L_TH_MIN], legs[1 - i, S.L_TH_MAX]
    rng_j = hi_j - lo_j
    if rng_j >= params[S.P_WIRE_MIN_RANGE_RAD] and (theta_j - lo_j) >= q_min * rng_j:
        legs[i, S.L_WIRE_SWAP] += 1.0
    else:
        legs[i, S.L_WIRE_SWAP] = 0.0
    n = params[S.P_N_AVG]
    if legs[i, S.L_WIRE_BAD] >= n:
        return safety.WIRING_SWAPPED if legs[i, S.L_WIRE_SWAP] >= n else safety.WIRING_HIP
    return safety.NONE


@njit(cache=True, error_model="numpy", inline="always")
def step_limit_nm(params, t_est, dt, ramping) -> float:
    """Largest desired-torque change in one tick, Nm: `torque_step_factor` x (the steepest
    profile slope at this stride period, plus the fade-in / cross-fade over one stride and a
    running ramp-down)."""
    m = max(params[S.P_MAG_NM], params[S.P_OLD_MAG_NM])
    per_s = params[S.P_TAU_SLOPE] * 100.0 / t_est + m / t_est
    if ramping > 0.0:
        per_s += m / ramping
    return params[S.P_TAU_STEP_FACTOR] * per_s * dt
