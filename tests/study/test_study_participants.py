import numpy as np
import pytest

from hipexo.config.defaults import EXO_MASS_KG, TRIAL_NOISE_SD_PCT
from hipexo.errors import InputError
from hipexo.twin.participants import (
    Delivered,
    gross_w,
    hip_work_rates_w,
    make_cohort,
    steady_net_w_per_kg,
)


def test_cohort_has_the_papers_anthropometrics_and_is_seeded():
    c = make_cohort(10, seed=0)
    mass = np.array([p.body_mass_kg for p in c])
    height = np.array([p.height_m for p in c])
    # paper §2.4: 65.3 +- 13.1 kg, 1.66 +- 0.08 m
    assert mass.mean() == pytest.approx(65.3, abs=1e-9) and mass.std(ddof=1) == pytest.approx(13.1)
    assert height.mean() == pytest.approx(1.66) and height.std(ddof=1) == pytest.approx(0.08)
    assert np.corrcoef(mass, height)[0, 1] == pytest.approx(0.6, abs=1e-9)
    assert [p.participant for p in c][:2] == ["P01", "P02"]
    assert make_cohort(10, seed=0) == c and make_cohort(10, seed=1) != c
    rest = np.array([p.rest_w_per_kg for p in c])
    assert 1.1 < rest.mean() < 1.7 and all(p.as_dict()["simulated"] for p in c)
    assert len(make_cohort(1, seed=0)) == 1
    with pytest.raises(InputError):
        make_cohort(0)


def test_empirical_model_is_built_on_the_papers_slope_planted_not_found():
    # The `empirical` model is constructed from the paper's numbers (slope -1.68 per
    # Nm/kg x % stride, best 9.1 % below Power-Off, No-Exo 4.8 % below the best): a study run
    # on it reproduces them by construction. Checked by hand at conditions the paper's chain
    # does not mention, and with the literal published numbers, not the constants' names.
    p = make_cohort(3, seed=0)[0]
    p = type(p)(**{**p.__dict__, "intercept_pct": 0.0})
    rng = np.random.default_rng(0)

    def net(kind, *args):
        return steady_net_w_per_kg("empirical", p, Delivered(kind, *args), rng, trial_noise_sd_pct=0)

    po, no = net("power_off"), net("no_exo")
    for end, mag in ((44.6, 0.11), (30.0, 0.05), (21.0, 0.08)):
        assert 100 * (net("powered", end, mag) / po - 1) == pytest.approx(-1.68 * mag * end, rel=1e-9)
    # -1.68 x 0.05 x 30 = -2.52 %: the hand value of one off-paper condition
    assert 100 * (net("powered", 30.0, 0.05) / po - 1) == pytest.approx(-2.52, abs=1e-9)
    assert no == pytest.approx(p.net_walking_w_per_kg)
    # Power-Off over No-Exo: 1 / (0.952 x 0.909) - 1 = 15.558 % (paper 9.1 % and 4.8 %)
    assert 100 * (po / no - 1) == pytest.approx(15.558, abs=1e-3)
    assert gross_w(p, 2.0) == pytest.approx((p.rest_w_per_kg + 2.0) * p.body_mass_kg)


def test_trial_noise_has_the_stated_sd():
    p = make_cohort(3, seed=0)[1]
    rng = np.random.default_rng(5)
    v = np.array([steady_net_w_per_kg("empirical", p, Delivered("no_exo"), rng) for _ in range(4000)])
    assert np.std(v / p.net_walking_w_per_kg - 1) == pytest.approx(TRIAL_NOISE_SD_PCT / 100, rel=0.05)


def test_hip_work_rates_hand_calculation():
    # theta = A sin(w t): extension velocity -A w cos(w t). A constant extension moment M does
    # mean positive power M A w / pi and as much negative: over whole periods.
    t = np.linspace(0.0, 10.0, 100001)
    a, w = 0.35, 2 * np.pi
    theta = a * np.sin(w * t)
    pos, neg, pos0, neg0 = hip_work_rates_w(t, theta, np.full_like(t, 40.0), np.full_like(t, 10.0))
    assert pos == pytest.approx(30.0 * a * w / np.pi, rel=1e-4)
    assert neg == pytest.approx(-30.0 * a * w / np.pi, rel=1e-4)
    assert pos0 == pytest.approx(40.0 * a * w / np.pi, rel=1e-4)


def test_joint_work_model_hand_calculation():
    p = make_cohort(3, seed=0)[2]
    p = type(p)(**{**p.__dict__, "intercept_pct": 0.0})
    rng = np.random.default_rng(0)
    po = steady_net_w_per_kg("joint-work", p, Delivered("power_off"), rng, trial_noise_sd_pct=0)
    no = steady_net_w_per_kg("joint-work", p, Delivered("no_exo"), rng, trial_noise_sd_pct=0)
    assert po / no == pytest.approx(1 + 0.01 * EXO_MASS_KG)  # Browning 2007, 1 %/kg
    # exo replaces 2 W of positive and 1.2 W of negative biological hip work
    d = Delivered("powered", 40.0, 0.1, hip_positive_w=8.0, hip_negative_w=-3.8,
                  hip_positive_unassisted_w=10.0, hip_negative_unassisted_w=-5.0)
    v = steady_net_w_per_kg("joint-work", p, d, rng, trial_noise_sd_pct=0)
    assert (po - v) * p.body_mass_kg == pytest.approx(2.0 / 0.25 + 1.2 / 1.20)
    with pytest.raises(InputError, match="metabolic model"):
        steady_net_w_per_kg("magic", p, d, rng)
