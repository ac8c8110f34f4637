"""Stride phase from the belt's vertical GRF: Schmitt-trigger heel strikes and the period.

Heel strike = the vertical GRF rising through the on-threshold (50 N) after it has stayed below
the off-threshold (20 N) for at least 100 ms (a Schmitt trigger with a minimum swing time, so
noise and the double-hump of stance cannot re-trigger it). The crossing time is interpolated
linearly between the two samples around it, which puts it within a fraction of a tick.

Stride period estimate T_est = mean of the last N (3) accepted stride durations. A duration is
accepted when it lies within 0.6-2.0 s and, once an estimate exists, within 0.75-1.25 x T_est.
Every heel strike restarts the phase, accepted or not; only accepted durations enter T_est.
After `reset_after` (3) consecutive rejections the estimate is considered wrong (the walking
speed changed) and restarts from scratch, so a single outlier accepted early cannot lock it out.

Phase % = 100 (t - t_hs) / T_est, saturating at 100 (DESIGN §4).
"""

from __future__ import annotations

import math

from numba import njit

from hipexo.control.state import (
    L_ARMED,
    L_BUF,
    L_BUF_POS,
    L_HS_T,
    L_N_ACC,
    L_N_HS,
    L_OFF_START,
    L_PREV_GRF,
    L_PREV_T,
    L_REJECT_RUN,
    L_T_EST,
    MAX_AVG,
    P_ACCEPT_HI,
    P_ACCEPT_LO,
    P_HS_MIN_OFF_S,
    P_HS_OFF,
    P_HS_ON,
    P_N_AVG,
    P_RESET_AFTER,
    P_STRIDE_MAX_S,
    P_STRIDE_MIN_S,
)


@njit(cache=True)
def register_heel_strike(t_hs: float, leg, params) -> bool:
    """Record a heel strike at `t_hs` (s) in one leg's state; True if its stride was accepted."""
    n_avg = min(int(params[P_N_AVG]), MAX_AVG)
    last = leg[L_HS_T]
    leg[L_HS_T] = t_hs
    leg[L_N_HS] += 1.0
    if math.isnan(last):
        return False
    d = t_hs - last
    ok = params[P_STRIDE_MIN_S] <= d <= params[P_STRIDE_MAX_S]
    est = leg[L_T_EST]
    if ok and not math.isnan(est):
        ok = params[P_ACCEPT_LO] * est <= d <= params[P_ACCEPT_HI] * est
    if not ok:
        leg[L_REJECT_RUN] += 1.0
        if leg[L_REJECT_RUN] >= params[P_RESET_AFTER]:
            leg[L_N_ACC] = 0.0
            leg[L_T_EST] = math.nan
            leg[L_REJECT_RUN] = 0.0
            leg[L_BUF_POS] = 0.0
        return False
    pos = int(leg[L_BUF_POS])
    leg[L_BUF + pos] = d
    leg[L_BUF_POS] = (pos + 1) % n_avg
    leg[L_N_ACC] += 1.0
    leg[L_REJECT_RUN] = 0.0
    n = min(int(leg[L_N_ACC]), n_avg)
    total = 0.0
    for k in range(n):
        total += leg[L_BUF + k]
    leg[L_T_EST] = total / n
    return True


@njit(cache=True)
def update_phase(t: float, grf_n: float, leg, params) -> bool:
    """Advance one leg's Schmitt trigger by one GRF sample; True when a heel strike occurred."""
    struck = False
    if grf_n < params[P_HS_OFF]:
        if math.isnan(leg[L_OFF_START]):
            leg[L_OFF_START] = t
        # 1e-9 s tolerance: sample times are sums of floating-point ticks
        if t - leg[L_OFF_START] >= params[P_HS_MIN_OFF_S] - 1e-9:
            leg[L_ARMED] = 1.0
    else:
        leg[L_OFF_START] = math.nan
        if leg[L_ARMED] == 1.0 and grf_n >= params[P_HS_ON]:
            g0 = leg[L_PREV_GRF]
            t0 = leg[L_PREV_T]
            t_hs = t
            if not math.isnan(g0) and g0 < params[P_HS_ON] and grf_n > g0:
                t_hs = t0 + (params[P_HS_ON] - g0) / (grf_n - g0) * (t - t0)
            leg[L_ARMED] = 0.0
            register_heel_strike(t_hs, leg, params)
            struck = True
    leg[L_PREV_GRF] = grf_n
    leg[L_PREV_T] = t
    return struck


@njit(cache=True)
def stride_pct(t: float, leg) -> float:
    """Phase, % of the estimated stride since the last heel strike (0 while unknown)."""
    est = leg[L_T_EST]
    hs = leg[L_HS_T]
    if math.isnan(est) or math.isnan(hs):
        return 0.0
    s = 100.0 * (t - hs) / est
    return min(max(s, 0.0), 100.0)


@njit(cache=True)
def phase_ready(leg, params) -> bool:
    """True once N strides have been accepted (assistance may start)."""
    return leg[L_N_ACC] >= params[P_N_AVG]
