"""Controller configuration (pydantic): the assistance profile, gains, thresholds.

`ControllerConfig.to_params()` turns it into the flat float64 array the njit tick reads
(`hipexo.control.state`). Gains are in the device's units; `gain_scale` maps each of them to SI:

    Kp_SI [m/s per N]       = gain_scale x kp
    Ki_SI [m/s per (N s)]   = gain_scale x ki
    Kd_SI [m/s per (N/s)]   = gain_scale x kd

Example
-------
>>> cfg = ControllerConfig(profile=ProfileParams(end_pct=30.0), kp=80)
>>> round(cfg.peak_torque_nm, 3)
7.183
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from hipexo.config import defaults as D
from hipexo.control import state as S
from hipexo.control.profile import profile_spans


class ProfileParams(BaseModel):
    """Extension-torque profile: timings in % of stride, peak magnitude in Nm/kg."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    onset_pct: float = Field(D.ONSET_PCT, ge=0.0, le=100.0, description="torque onset, % stride")
    peak_pct: float = Field(D.PEAK_PCT, ge=0.0, le=100.0, description="peak timing, % stride")
    end_pct: float = Field(D.END_PCT, ge=0.0, le=100.0, description="end timing, % stride")
    magnitude_nm_per_kg: float = Field(
        D.MAGNITUDE_NM_PER_KG, ge=0.0, le=1.0, description="peak torque / body mass, Nm/kg"
    )

    @model_validator(mode="after")
    def _spans(self) -> ProfileParams:
        profile_spans(self.onset_pct, self.peak_pct, self.end_pct)
        return self


class ControllerConfig(BaseModel):
    """Everything the bilateral controller needs. Defaults: the paper's optimised device."""

    # No inf/NaN anywhere: an infinite gain makes inf x 0 = NaN velocity commands.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    profile: ProfileParams = Field(default_factory=ProfileParams)
    body_mass_kg: float = Field(D.BODY_MASS_KG, gt=0.0, le=300.0)
    kp: float = Field(D.KP, ge=0.0, description="proportional gain, device units")
    ki: float = Field(D.KI, ge=0.0, description="integral gain, device units")
    kd: float = Field(D.KD, ge=0.0, description="derivative gain, device units")
    gain_scale: float = Field(D.GAIN_SCALE, gt=0.0, description="SI per device gain unit")
    v_max_m_per_s: float = Field(D.MOTOR_V_MAX_M_PER_S, gt=0.0)
    lever_arm_m: float = Field(D.LEVER_ARM_M, gt=0.0)
    flexion_spring_nm_per_rad: float = Field(D.FLEXION_SPRING_NM_PER_RAD, ge=0.0)
    flexion_spring_slack_rad: float = D.FLEXION_SPRING_SLACK_RAD
    pretension_n: float = Field(D.PRETENSION_N, ge=0.0)
    fuse_n: float = Field(D.SOFTWARE_FUSE_N, gt=0.0)
    load_cell_range_n: tuple[float, float] = D.LOAD_CELL_RANGE_N
    load_cell_stale_s: float = Field(D.LOAD_CELL_STALE_S, gt=0.0)
    heartbeat_timeout_s: float = Field(D.HEARTBEAT_TIMEOUT_S, gt=0.0)
    heartbeat_future_tolerance_s: float = Field(D.HEARTBEAT_FUTURE_TOLERANCE_S, ge=0.0)
    heel_strike_on_n: float = D.HEEL_STRIKE_ON_N
    heel_strike_off_n: float = D.HEEL_STRIKE_OFF_N
    heel_strike_min_off_s: float = Field(D.HEEL_STRIKE_MIN_OFF_S, ge=0.0)
    stride_min_s: float = Field(D.STRIDE_MIN_S, gt=0.0)
    stride_max_s: float = Field(D.STRIDE_MAX_S, gt=0.0)
    stride_accept_ratio: tuple[float, float] = D.STRIDE_ACCEPT_RATIO
    stride_timeout_ratio: float = Field(D.STRIDE_TIMEOUT_RATIO, gt=1.0)
    stride_average_count: int = Field(D.STRIDE_AVERAGE_COUNT, ge=1, le=S.MAX_AVG)
    stride_reset_after: int = Field(D.STRIDE_RESET_AFTER, ge=1)
    derivative_filter_hz: float = Field(D.DERIVATIVE_FILTER_HZ, gt=0.0)
    dt_s: float = Field(D.CONTROL_DT_S, gt=0.0, description="nominal tick, s")

    @model_validator(mode="after")
    def _consistent(self) -> ControllerConfig:
        lo, hi = self.load_cell_range_n
        if not lo < hi:
            raise ValueError("load_cell_range_n must be (low, high) with low < high")
        if not self.heel_strike_off_n < self.heel_strike_on_n:
            raise ValueError("heel_strike_off_n must be below heel_strike_on_n")
        if not self.stride_min_s < self.stride_max_s:
            raise ValueError("stride_min_s must be below stride_max_s")
        a, b = self.stride_accept_ratio
        if not 0.0 < a < 1.0 < b:
            raise ValueError("stride_accept_ratio must be (low < 1, high > 1)")
        if self.peak_torque_nm / self.lever_arm_m > self.fuse_n:
            raise ValueError(
                f"peak torque {self.peak_torque_nm:.1f} Nm needs more than the "
                f"{self.fuse_n:g} N fuse through a {self.lever_arm_m:g} m lever"
            )
        return self

    @property
    def peak_torque_nm(self) -> float:
        """Peak desired extension torque M = magnitude x body mass, Nm."""
        return self.profile.magnitude_nm_per_kg * self.body_mass_kg

    def profile_array(self, profile: ProfileParams | None = None) -> np.ndarray:
        """(onset, peak, end, peak_nm) of `profile` (default: this config's) for this mass."""
        p = profile or self.profile
        return np.array(
            [p.onset_pct, p.peak_pct, p.end_pct, p.magnitude_nm_per_kg * self.body_mass_kg]
        )

    def to_params(self) -> np.ndarray:
        """The flat parameter array of the njit tick (SI gains)."""
        p = np.zeros(S.N_PARAMS)
        prof = self.profile_array()
        p[S.P_ONSET : S.P_MAG_NM + 1] = prof
        p[S.P_OLD_ONSET : S.P_OLD_MAG_NM + 1] = prof
        p[S.P_KP] = self.gain_scale * self.kp
        p[S.P_KI] = self.gain_scale * self.ki
        p[S.P_KD] = self.gain_scale * self.kd
        p[S.P_V_MAX] = self.v_max_m_per_s
        # The integral term alone may at most saturate the motor: anti-windup clamp.
        p[S.P_I_MAX] = self.v_max_m_per_s / p[S.P_KI] if p[S.P_KI] > 0 else 0.0
        p[S.P_LEVER_M] = self.lever_arm_m
        p[S.P_FLEX_K] = self.flexion_spring_nm_per_rad
        p[S.P_FLEX_SLACK] = self.flexion_spring_slack_rad
        p[S.P_PRETENSION] = self.pretension_n
        p[S.P_FUSE_N] = self.fuse_n
        p[S.P_LC_MIN], p[S.P_LC_MAX] = self.load_cell_range_n
        p[S.P_STALE_S] = self.load_cell_stale_s
        p[S.P_HEARTBEAT_S] = self.heartbeat_timeout_s
        p[S.P_HS_ON] = self.heel_strike_on_n
        p[S.P_HS_OFF] = self.heel_strike_off_n
        p[S.P_HS_MIN_OFF_S] = self.heel_strike_min_off_s
        p[S.P_STRIDE_MIN_S] = self.stride_min_s
        p[S.P_STRIDE_MAX_S] = self.stride_max_s
        p[S.P_ACCEPT_LO], p[S.P_ACCEPT_HI] = self.stride_accept_ratio
        p[S.P_TIMEOUT_RATIO] = self.stride_timeout_ratio
        p[S.P_N_AVG] = self.stride_average_count
        p[S.P_DFILT_HZ] = self.derivative_filter_hz
        p[S.P_DT_S] = self.dt_s
        p[S.P_RESET_AFTER] = self.stride_reset_after
        p[S.P_HB_FUTURE_S] = self.heartbeat_future_tolerance_s
        return p
