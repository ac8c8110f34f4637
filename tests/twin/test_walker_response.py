"""The walker's response to assistance (PLANTED paper eq. 3-5), measured by the analysis."""

import numpy as np
import pytest

from hipexo.analysis.biomech import analyse_trial
from hipexo.analysis.moments import mean_positive
from hipexo.config.defaults import BELT_SPEED_M_PER_S
from hipexo.twin.config import TwinConfig
from hipexo.twin.gait_kinetics import (
    WalkerResponse,
    belt_kinetics,
    burst_response_model,
    person_gait,
    planted_changes,
    total_hip_moment_nm,
    walker_response,
)
from hipexo.twin.walking import generate_walking

MASS = 70.0


def test_planted_changes_hand_calculation():
    d = planted_changes(0.12, 49.0)
    assert d["hip_moment"] == pytest.approx(-0.011 * 0.12 * 49.0)
    assert d["preload"] == pytest.approx(0.001 * 0.12 * 49.0**2)
    assert d["push_off"] == pytest.approx(3.470 * 0.12 - 0.114 * 0.12 * 49.0)
    assert planted_changes(0.0, 49.0) == {"hip_moment": 0.0, "preload": 0.0, "push_off": 0.0}
    person = person_gait(0, 3)
    assert walker_response(0.0, float("nan"), person) == person


def _bursts(w, resp):
    kin = belt_kinetics(w.t_s, w.grf_vertical_n, push_off_gain=resp.push_off_gain,
                        valley_bw=resp.valley_bw)
    f = {leg: np.column_stack([kin.force_x_n[:, j], kin.force_y_n[:, j], kin.force_z_n[:, j]])
         for j, leg in enumerate("rl")}
    s = analyse_trial(w.t_s, f["r"], f["l"], mass_kg=MASS,
                      belt_speed_m_per_s=BELT_SPEED_M_PER_S).summary()
    return {b: np.mean([s["burst_mean_power_w_per_kg"][leg][b] for leg in "rl"])
            for b in ("preload", "push_off")}, s


def test_analysis_finds_the_planted_burst_changes():
    """Another walker (mass, seed, duration) than the one the response model was measured on:
    the analysis pipeline recovers the planted changes to ~0.03 W/kg."""
    _, resid = burst_response_model()
    assert np.all(resid < 0.01)
    w = generate_walking(16.0, MASS, 21, TwinConfig())
    person = person_gait(4, 2)
    base, summary = _bursts(w, person)
    for mag, tim in ((0.12, 49.0), (0.12, 21.0), (0.06, 35.0)):
        got, _ = _bursts(w, walker_response(mag, tim, person))
        want = planted_changes(mag, tim)
        assert got["preload"] - base["preload"] == pytest.approx(want["preload"], abs=0.03)
        assert got["push_off"] - base["push_off"] == pytest.approx(want["push_off"], abs=0.03)
    # both kinds are reported: stride-averaged work rates are the smaller ones
    wr = np.mean([summary["work_rate_w_per_kg"][leg]["push_off"] for leg in "rl"])
    assert 0.0 < wr < base["push_off"] / 2


def test_biological_hip_moment_falls_by_the_planted_amount():
    w = generate_walking(6.0, MASS, 3, TwinConfig())
    t, hs = w.t_s, w.heel_strikes_s
    plain = total_hip_moment_nm(t, hs, MASS)
    resp = walker_response(0.12, 49.0, WalkerResponse())
    bio = total_hip_moment_nm(t, hs, MASS, resp.extension_scale)
    np.testing.assert_array_equal(bio[plain <= 0], plain[plain <= 0])  # flexion untouched
    m0 = mean_positive(plain[:, 0]) / MASS
    m1 = mean_positive(bio[:, 0]) / MASS
    # the scale is set on the normative curve; this walker's strides vary: within 5 %
    assert m1 - m0 == pytest.approx(-0.011 * 0.12 * 49.0, rel=0.05)
