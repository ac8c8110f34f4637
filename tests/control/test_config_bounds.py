"""Every bound of the controller configuration at its edge: the edge value itself (valid or not,
as the quantity's meaning says) and the nearest float beyond it, which must fail with an error
naming the field that is wrong (a clear error, not a later crash or a silent odd setting)."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from hipexo.config.defaults import PROFILE_FUSE_MARGIN_N
from hipexo.control import state as S
from hipexo.control.config import ChainModel, ControllerConfig, ProfileParams
from hipexo.control.limits import profile_peak_force_n
from hipexo.control.phase import register_heel_strike
from hipexo.control.profile import profile_spans

DOWN, UP = -math.inf, math.inf
ZERO_TORQUE = {"profile": ProfileParams(magnitude_nm_per_kg=0.0)}  # no fuse limit on the rest


def _beyond(x: float, direction: float) -> float:
    return float(np.nextafter(x, direction))


def _fails_on(model, field: str, **kwargs) -> None:
    with pytest.raises(ValidationError) as err:
        model(**kwargs)
    assert [e["loc"] for e in err.value.errors()] == [(field,)]


# timings are stride percentages, 0-100 inclusive; the magnitude 0-1 Nm/kg inclusive
# (onset 60 / peak 80 leaves room for an end at 0 or 100 % with rise + fall < 100)
@pytest.mark.parametrize(
    "field, edge, beyond, base",
    [("onset_pct", 0.0, DOWN, {}), ("onset_pct", 100.0, UP, {}),
     ("peak_pct", 0.0, DOWN, {}), ("peak_pct", 100.0, UP, {}),
     ("end_pct", 0.0, DOWN, {"onset_pct": 60.0, "peak_pct": 80.0}),
     ("end_pct", 100.0, UP, {"onset_pct": 60.0, "peak_pct": 80.0}),
     ("magnitude_nm_per_kg", 0.0, DOWN, {}), ("magnitude_nm_per_kg", 1.0, UP, {})],
)  # fmt: skip
def test_profile_bounds_are_inclusive_and_name_the_field(field, edge, beyond, base):
    assert getattr(ProfileParams(**base, **{field: edge}), field) == edge
    _fails_on(ProfileParams, field, **base, **{field: _beyond(edge, beyond)})


# quantities that may be zero (a gain, a spring, a tolerance): 0 valid, the float below not
@pytest.mark.parametrize(
    "field",
    ["kp", "ki", "kd", "flexion_spring_nm_per_rad", "pretension_n",
     "heartbeat_future_tolerance_s", "heel_strike_min_off_s"],
)  # fmt: skip
def test_zero_is_valid_and_negative_is_not(field):
    p = ControllerConfig(**{field: 0.0}).to_params()
    assert np.all(np.isfinite(p))
    _fails_on(ControllerConfig, field, **{field: _beyond(0.0, DOWN)})


# quantities that must be positive (a mass, a time, a rate, a length, a fuse): 0 invalid, a
# small positive value valid (below 1, so a bound moved to 1 is caught too)
@pytest.mark.parametrize(
    "field, small, base",
    [("body_mass_kg", 0.5, {}), ("gain_scale", 1e-6, {}), ("v_max_m_per_s", 0.5, {}),
     ("lever_arm_m", 0.5, {}), ("fuse_n", 62.0, ZERO_TORQUE), ("load_cell_stale_s", 1e-3, {}),
     ("heartbeat_timeout_s", 0.05, {}), ("stride_min_s", 0.3, {}),
     ("stride_max_s", 0.9, {"stride_min_s": 0.3}), ("derivative_filter_hz", 0.5, {}),
     ("dt_s", 5e-4, {})],
)  # fmt: skip
def test_zero_is_invalid_and_a_small_positive_value_is_valid(field, small, base):
    assert getattr(ControllerConfig(**base, **{field: small}), field) == small
    _fails_on(ControllerConfig, field, **base, **{field: 0.0})


def test_body_mass_up_to_300_kg():
    light = ProfileParams(magnitude_nm_per_kg=0.05)  # 15 Nm at 300 kg: 150 N, below the fuse
    assert ControllerConfig(body_mass_kg=300.0, profile=light).peak_torque_nm == pytest.approx(15.0)
    _fails_on(ControllerConfig, "body_mass_kg", body_mass_kg=_beyond(300.0, UP), profile=light)


def test_timeout_ratio_must_exceed_one():
    # a heel strike is missing only after more than one estimated stride
    assert ControllerConfig(stride_timeout_ratio=_beyond(1.0, UP)).stride_timeout_ratio > 1.0
    _fails_on(ControllerConfig, "stride_timeout_ratio", stride_timeout_ratio=1.0)


@pytest.mark.parametrize("n", [1, S.MAX_AVG])
def test_stride_average_of_1_to_max_avg_strides(n):
    # the estimate is the mean of the last n accepted durations (n = 1: the last one)
    p = ControllerConfig(stride_average_count=n).to_params()
    legs, _, _ = S.new_state()
    durations = 1.0 + 0.01 * np.arange(10)  # accepted: within 0.75-1.25 of every estimate
    for t in np.concatenate([[0.0], np.cumsum(durations)]):
        register_heel_strike(t, legs, 0, p)
    assert legs[0, S.L_T_EST] == pytest.approx(durations[-n:].mean(), rel=1e-12)


@pytest.mark.parametrize("n", [0, S.MAX_AVG + 1])
def test_stride_average_outside_1_to_max_avg_is_rejected(n):
    _fails_on(ControllerConfig, "stride_average_count", stride_average_count=n)


def test_the_estimate_restarts_after_stride_reset_after_rejections():
    # reset_after = 1: one rejected stride restarts the estimate; 0 is meaningless
    p = ControllerConfig(stride_reset_after=1).to_params()
    legs, _, _ = S.new_state()
    for t in (0.0, 1.0, 2.0):
        register_heel_strike(t, legs, 0, p)
    assert legs[0, S.L_N_ACC] == 2 and legs[0, S.L_T_EST] == 1.0
    assert not register_heel_strike(2.1, legs, 0, p)  # 0.1 s: rejected, restart at once
    assert legs[0, S.L_N_ACC] == 0 and math.isnan(legs[0, S.L_T_EST])
    _fails_on(ControllerConfig, "stride_reset_after", stride_reset_after=0)


@pytest.mark.parametrize(
    "kwargs",
    [{"load_cell_range_n": (10.0, 10.0)}, {"heel_strike_off_n": 50.0},
     {"stride_min_s": 1.0, "stride_max_s": 1.0}, {"stride_accept_ratio": (0.0, 1.25)},
     {"stride_accept_ratio": (1.0, 1.25)}, {"stride_accept_ratio": (0.75, 1.0)}],
)  # fmt: skip
def test_ordered_pairs_must_be_strictly_ordered(kwargs):
    # an empty range would fault or reject everything; a ratio of 1 rejects any real stride
    with pytest.raises(ValidationError, match=next(iter(kwargs))):  # the message names it
        ControllerConfig(**kwargs)


def test_ratio_bounds_just_inside_are_valid():
    lo, hi = _beyond(1.0, DOWN), _beyond(1.0, UP)
    cfg = ControllerConfig(stride_accept_ratio=(lo, hi), load_cell_range_n=(0.0, 1e-9),
                           heel_strike_off_n=_beyond(50.0, DOWN), heel_strike_on_n=50.0)
    assert cfg.stride_accept_ratio == (lo, hi)


def test_a_profile_exactly_at_the_fuse_rule_is_valid_and_above_it_is_not():
    # the rule: peak torque + the flexion springs' torque at -20 deg, through the lever, at most
    # the fuse less its 30 N margin. By hand at the defaults: 0.11 x 65.3 = 7.183 Nm; springs
    # 3 x (0.70 + 0.3491) = 3.1472 Nm; (7.183 + 3.1472) / 0.10 = 103.30 N, + 30 N = 133.30 N
    cfg = ControllerConfig()
    at = profile_peak_force_n(cfg.peak_torque_nm, cfg.lever_arm_m, cfg.flexion_spring_nm_per_rad,
                              cfg.flexion_spring_slack_rad, cfg.pretension_n) + PROFILE_FUSE_MARGIN_N
    assert at == pytest.approx(133.302, abs=1e-3)
    assert ControllerConfig(fuse_n=at).fuse_n == at
    with pytest.raises(ValidationError, match="fuse"):
        ControllerConfig(fuse_n=_beyond(at, DOWN))


def test_a_validated_profile_cannot_be_edited_into_an_invalid_one():
    # frozen: an assignment would skip the rise + fall < 100 check (27 + 78 here)
    p = ProfileParams()
    with pytest.raises(ValidationError, match="frozen"):
        p.end_pct = 95.0
    assert p.end_pct == ProfileParams().end_pct and sum(profile_spans(p.onset_pct, p.peak_pct, p.end_pct)) < 100


# the chain model of the cross-check (issue 21): stiffnesses and the creep time positive,
# the stiffening and the wrap's friction from 0, the wrap at most mu theta = 3 (capstan e^3)
@pytest.mark.parametrize(
    "field, small",
    [("spring_stiffness_n_per_m", 0.5), ("cable_stiffness_n_per_m", 0.5),
     ("tissue_stiffness_n_per_m", 0.5), ("creep_stiffness_n_per_m", 0.5)],
)  # fmt: skip
def test_chain_stiffnesses_must_be_positive(field, small):
    assert getattr(ChainModel(**{field: small}), field) == small
    _fails_on(ChainModel, field, **{field: 0.0})


@pytest.mark.parametrize("field, edge, beyond", [
    ("tissue_stiffening_n_per_m2", 0.0, DOWN), ("sheath_mu_wrap", 0.0, DOWN), ("sheath_mu_wrap", 3.0, UP)])
def test_chain_bounds_are_inclusive_and_name_the_field(field, edge, beyond):
    assert getattr(ChainModel(**{field: edge}), field) == edge
    _fails_on(ChainModel, field, **{field: _beyond(edge, beyond)})


def test_the_creep_time_must_exceed_two_ticks_and_no_creep_is_none():
    # alpha = dt / tau must stay below 1/2 at 1 kHz: tau > 2 ms
    just = _beyond(0.002, UP)
    assert ChainModel(creep_time_s=just).creep_time_s == just
    _fails_on(ChainModel, "creep_time_s", creep_time_s=0.002)
    p = ControllerConfig(chain=ChainModel(creep_stiffness_n_per_m=None)).to_params()
    assert p[S.P_CH_CREEP_K] == math.inf


def test_the_chain_model_is_frozen_and_finite():
    ch = ChainModel()
    with pytest.raises(ValidationError, match="frozen"):
        ch.cable_stiffness_n_per_m = 1.0
    _fails_on(ChainModel, "cable_stiffness_n_per_m", cable_stiffness_n_per_m=math.inf)


@pytest.mark.parametrize("field, edge, beyond, valid", [
    ("crosscheck_abs_n", 0.0, UP, False), ("crosscheck_rel", 0.0, DOWN, True),
    ("crosscheck_rel", 1.0, DOWN, False), ("torque_step_factor", 1.0, DOWN, True)])
def test_crosscheck_and_step_bounds_at_their_edges(field, edge, beyond, valid):
    """A tolerance of 0 N would fault on noise; a relative one of 100 % never; a torque step
    below the profile's own steepest slope could not follow the profile."""
    inside = edge if valid else _beyond(edge, beyond)
    outside = _beyond(edge, beyond) if valid else edge
    assert getattr(ControllerConfig(**{field: inside}), field) == inside
    _fails_on(ControllerConfig, field, **{field: outside})


@pytest.mark.parametrize("ticks, ok", [(1, True), (50, True), (0, False), (51, False)])
def test_crosscheck_ticks_from_1_to_50(ticks, ok):
    if ok:
        assert ControllerConfig(crosscheck_ticks=ticks).to_params()[S.P_XC_TICKS] == ticks
    else:
        _fails_on(ControllerConfig, "crosscheck_ticks", crosscheck_ticks=ticks)


def test_the_signal_checks_are_on_by_default_and_encoded_0_or_1():
    """The controller reads 1 as on and 0 as off (2: the model runs and nothing latches), so
    an off check must be exactly 0."""
    on = ControllerConfig()
    assert on.crosscheck is True and on.wiring_check is True
    p = on.to_params()
    assert p[S.P_XC_ON] == 1.0 and p[S.P_WIRE_ON] == 1.0
    p = ControllerConfig(crosscheck=False, wiring_check=False).to_params()
    assert p[S.P_XC_ON] == 0.0 and p[S.P_WIRE_ON] == 0.0


def test_the_offset_adapts_over_two_seconds():
    # alpha = dt / 2 s per tick: 1e-3 / 2 at 1 kHz, 2e-3 / 2 at 500 Hz
    assert ControllerConfig().to_params()[S.P_XC_ADAPT_ALPHA] == pytest.approx(5e-4, rel=1e-12)
    assert ControllerConfig(dt_s=2e-3).to_params()[S.P_XC_ADAPT_ALPHA] == pytest.approx(1e-3, rel=1e-12)


def test_the_torque_slope_is_the_steeper_side_by_hand():
    """pi M / (2 W) over the shorter side: a fall that wraps past heel strike (peak 90 %, end
    5 %: 15 %) against a 30 % rise; M = 0.1 Nm/kg x 65 kg = 6.5 Nm -> pi 6.5 / 30 Nm/%. A zero
    profile has no slope."""
    prof = ProfileParams(onset_pct=60.0, peak_pct=90.0, end_pct=5.0, magnitude_nm_per_kg=0.1)
    p = ControllerConfig(profile=prof, body_mass_kg=65.0).to_params()
    assert p[S.P_TAU_SLOPE] == pytest.approx(math.pi * 6.5 / 30.0, rel=1e-12)
    assert ControllerConfig(**ZERO_TORQUE).to_params()[S.P_TAU_SLOPE] == 0.0
