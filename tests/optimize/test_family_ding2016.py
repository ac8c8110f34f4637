"""The ding2016 held-out participant family (SIMULATED), loaded by path as a lab's file would be,
against what it was written to reproduce: Ding 2016's four means and their spread, the published
bout error, Quinlivan 2017's rising dose-response, and the protocol's own must-holds."""

import math
from pathlib import Path

import numpy as np
import pytest

from hipexo.optimize.protocol import load_participant_model, score

from ._family_checks import BOUNDS, assert_optimum_is_a_minimum

FILE = Path(__file__).resolve().parents[2] / "src" / "hipexo" / "optimize" / "families" / "ding2016.py"
TRAINED_S = 1e12  # assisted seconds after which practice has run out


@pytest.fixture(scope="module")
def model():
    return load_participant_model(FILE)


@pytest.fixture(scope="module")
def fam(model):
    return model.module


def trained(people):
    for p in people:
        p.assisted_s = TRAINED_S
    return people


def test_loads_by_path_like_a_users_file_and_the_cohort_is_reproducible(model):
    assert model.name == "ding2016" and model.module.__name__.startswith("hipexo_participant_model_")
    a, b, c = model.cohort(5, 7), model.cohort(5, 7), model.cohort(5, 8)
    key = [(p.mass_kg, p.power_off_net_w_per_kg, p.depth_final, p.work_sat, p.lobe_start_final, p.lobe_len) for p in a]
    assert key == [(p.mass_kg, p.power_off_net_w_per_kg, p.depth_final, p.work_sat, p.lobe_start_final, p.lobe_len)
                   for p in b]
    assert key != [(p.mass_kg, p.power_off_net_w_per_kg, p.depth_final, p.work_sat, p.lobe_start_final, p.lobe_len)
                   for p in c]


def test_power_off_and_zero_magnitude_are_the_power_off_level(model, fam):
    p = model.cohort(1, 0)[0]
    assert p.true_net_w_per_kg(None) == p.power_off_net_w_per_kg and p.change_pct(None) == 0.0
    zero = {**fam.condition("ESLP"), "magnitude_nm_per_kg": 0.0}
    assert p.change_pct(zero) == 0.0
    net, se = p.measure(None, 120.0, np.random.default_rng(1))
    assert math.isfinite(net) and se > 0.0
    assert p.walked_s == 120.0 and p.assisted_s == 0.0  # Power-Off walking teaches nothing


def test_profile_and_hip_speed_integrals_by_hand(fam):
    # a half-cosine rise and fall each hold half their span: mean = (rise + fall) / 2 / 100
    s = fam._shape(80.0, 10.0, 40.0)
    assert float(np.mean(s)) == pytest.approx((30.0 + 30.0) / 2.0 / 100.0, abs=1e-12)
    assert s.max() == pytest.approx(1.0) and float(s[fam.GRID == 60.0][0]) == 0.0
    # both half-sines sweep the same angle: each mean is lobe_len * 2 / (100 pi)
    ext, flex = fam.hip_speed(90.0, 64.0)
    assert float(np.mean(ext)) == pytest.approx(64.0 * 2.0 / (100.0 * math.pi), rel=1e-4)
    assert float(np.mean(flex)) == pytest.approx(64.0 * 2.0 / (100.0 * math.pi), rel=1e-4)
    assert not np.any((ext > 0) & (flex > 0))


def test_the_cohort_reproduces_ding2016s_four_means_within_their_se(model, fam):
    people = trained(model.cohort(4000, 11))
    means = {c: float(np.mean([p.change_pct(fam.condition(c)) for p in people])) for c in fam.CONDITIONS}
    # Ding 2016 (mean +- SE, n = 8): ESEP -5.7 +- 1.5, ESLP -8.5 +- 0.9, LSEP -6.3 +- 1.4, LSLP -7.1 +- 1.9
    for c, (pub, se) in {"ESEP": (-5.7, 1.5), "ESLP": (-8.5, 0.9), "LSEP": (-6.3, 1.4), "LSLP": (-7.1, 1.9)}.items():
        assert means[c] == pytest.approx(pub, abs=se), (c, means[c])
    assert min(means, key=means.get) == "ESLP"  # early start, late peak saved the most


def test_the_between_person_spread_is_ding2016s_with_the_error_of_a_4_min_measurement(model, fam):
    people = trained(model.cohort(2000, 12))
    rng = np.random.default_rng(5)
    var = []
    for c in fam.CONDITIONS:
        ch = []
        for p in people:
            off, _ = p.measure(None, 240.0, rng)
            on, _ = p.measure(fam.condition(c), 240.0, rng)
            ch.append(100.0 * (on / off - 1.0))
        var.append(np.var(ch, ddof=1))
    pooled = math.sqrt(float(np.mean(var)))
    # Ding 2016: SE sqrt(8) pooled over the four conditions = 4.15 %; with 4 x 7 = 28 df its 95 %
    # interval is 4.15 x (0.794 .. 1.352) = 3.30 .. 5.62 % (chi-square, by hand)
    assert 3.30 <= pooled <= 5.62, pooled


@pytest.mark.parametrize(("bout_s", "mae_pct"), [(60.0, 10.0), (90.0, 6.268), (120.0, 4.5), (240.0, 1.0)])
def test_bout_error_has_the_published_mae_and_t5_tails(model, bout_s, mae_pct):
    # published MAE (Zhang 2017 data, Martin & Collins): 10 % at 1 min, 4.5 % at 2, 1 % at 4;
    # at 1.5 min log-log: 10 x 0.45^(log 1.5 / log 2) = 6.268 %. A unit-variance t(5) has
    # E|T| = 4 / (sqrt(3) pi) = 0.7351, so SD = MAE / 0.7351 (a Gaussian would be MAE / 0.7979)
    p = model.cohort(1, 2)[0]
    level, n = 3.0, 20000
    p.last_level = level  # no carry-over
    rng = np.random.default_rng(3)
    draws = np.array([p.estimate(level, bout_s, rng) for _ in range(n)])
    err = (draws[:, 0] - level) / level
    t_mae = 4.0 / (math.sqrt(3.0) * math.pi)
    assert draws[0, 1] == pytest.approx(mae_pct / 100.0 * level / t_mae, rel=1e-3)  # the SE it reports
    # the MAE's sampling SE is sqrt(1 - 0.7351^2) / 0.7351 / sqrt(n) = 0.65 % of it: 4 SE
    assert float(np.mean(np.abs(err))) == pytest.approx(mae_pct / 100.0, rel=4 * 0.0065)
    # the SD's: sqrt((2 + 6) / n) / 2 = 1.0 % (t(5) has excess kurtosis 6): 4 SE
    assert float(np.std(err, ddof=1)) == pytest.approx(mae_pct / 100.0 / t_mae, rel=4 * 0.010)


def test_a_short_bout_carries_the_level_before_by_hand(model):
    p = model.cohort(1, 2)[0]
    p.last_level = 3.3
    got, _ = p.estimate(3.0, 90.0, np.random.default_rng(9))
    p.last_level = 3.0
    plain, _ = p.estimate(3.0, 90.0, np.random.default_rng(9))
    assert got - plain == pytest.approx(0.15 * math.exp(-1.0) * 0.3, rel=1e-9)  # 15 % e^(-90/90) of 0.3


def test_practice_follows_its_power_law_on_the_wearers_own_clock(model, fam):
    assert fam.practice(0.0) == 1.0 and fam.practice(300.0) == pytest.approx(2 ** -0.5)
    assert fam.practice(8100.0) == pytest.approx(28 ** -0.5)
    p = model.cohort(1, 4)[0]
    depth0, start0 = p.state()
    assert depth0 == pytest.approx(0.7 * p.depth_final) and start0 == pytest.approx(p.lobe_start_final + 2.0)
    before = p.change_pct(fam.condition("ESLP"))
    rng = np.random.default_rng(0)
    p.measure(None, 300.0, rng)
    assert p.change_pct(fam.condition("ESLP")) == before  # Power-Off walking: no practice
    p.measure(fam.condition("LSLP"), 300.0, rng)
    assert p.assisted_s == 300.0
    depth, start = p.state()
    assert depth == pytest.approx(p.depth_final * (1 - 0.3 / math.sqrt(2.0)))
    assert start == pytest.approx(p.lobe_start_final + 2.0 / math.sqrt(2.0))
    assert p.change_pct(fam.condition("ESLP")) < before  # it has learnt to use the device


def test_magnitude_keeps_helping_in_the_extension_phase_and_turns_over_outside_it(model, fam):
    p = trained(model.cohort(1, 6))[0]
    mags = np.linspace(0.0, 0.6, 25)
    inside = [p.change_pct({**fam.condition("ESLP"), "magnitude_nm_per_kg": m}) for m in mags]
    assert np.all(np.diff(inside) < 0.0)  # Quinlivan 2017: continually decreasing over the range
    # torque running on through the flexion phase (end 80 %): the magnitude response turns over
    late = [p.change_pct({**fam.condition("ESLP"), "end_pct": 80.0, "magnitude_nm_per_kg": m}) for m in mags]
    k = int(np.argmin(late))
    assert 0 < k < len(mags) - 1 and late[-1] > late[k]


def test_optimum_is_a_true_minimum_and_takes_unwrapped_timings(model):
    for i, p in enumerate(model.cohort(2, 21)):
        if i:
            p.assisted_s = 1800.0  # an adapted wearer: the optimum of now
        assert_optimum_is_a_minimum(p, n=1500)
    p = model.cohort(1, 22)[0]
    box = {"onset_pct": (75.0, 100.0), "peak_pct": (5.0, 35.0), "end_pct": (30.0, 65.0),
           "magnitude_nm_per_kg": (0.0, 0.25)}
    unwrapped = {**box, "peak_pct": (105.0, 135.0), "end_pct": (130.0, 165.0)}
    a, b = p.optimum(box), p.optimum(unwrapped)
    assert p.change_pct(b) == pytest.approx(p.change_pct(a), abs=1e-6)
    assert a["magnitude_nm_per_kg"] == pytest.approx(0.25, abs=1e-4)  # the rising dose-response
    assert all(box[k][0] - 1e-9 <= v <= box[k][1] + 1e-9 for k, v in a.items())


def test_rescoring_through_the_protocol(model):
    p = trained(model.cohort(1, 23))[0]
    best = p.optimum(BOUNDS)
    assert score(model, 0, p, best, BOUNDS)["fraction_of_achievable"] == pytest.approx(1.0, abs=1e-9)
    off = {**best, "magnitude_nm_per_kg": 0.0}
    assert score(model, 0, p, off, BOUNDS)["fraction_of_achievable"] == pytest.approx(0.0, abs=1e-12)
