"""The per-bout fit recovers a known steady state from a bout shorter than 2 tau."""

import math

import numpy as np
import pytest

from hipexo.optimize.transition import change_pct, estimate_bout

TAU = 42.0


def first_order(t, t0, y0, yss):
    return yss + (y0 - yss) * np.exp(-(t - t0) / TAU)


def test_noise_free_bout_of_60_s_gives_the_asymptote_exactly():
    t0, mass, rest = 500.0, 70.0, 1.4
    t = t0 + np.arange(1.5, 60.0, 3.0)  # 60 s < 2 tau = 84 s: far from steady state at the end
    gross = first_order(t, t0, 250.0, 330.0)
    assert gross[-1] < 330.0 - 5.0  # still 6 W short: a mean of the last breaths would be wrong
    est = estimate_bout(t, gross, t0, t0 + 60.0, rest_w_per_kg=rest, body_mass_kg=mass)
    assert est.net_w_per_kg == pytest.approx(330.0 / mass - rest, abs=1e-9)
    assert est.n_breaths == t.size


def test_noisy_bout_estimate_is_within_its_standard_error():
    rng = np.random.default_rng(2)
    t0 = 0.0
    hits = 0
    for _ in range(200):
        t = np.sort(rng.uniform(0.5, 75.0, 25))
        y = first_order(t, t0, 400.0, 300.0) + rng.normal(0.0, 8.0, t.size)
        est = estimate_bout(t, y, t0, 75.0, rest_w_per_kg=0.0, body_mass_kg=1.0)
        hits += abs(est.net_w_per_kg - 300.0) < 1.96 * est.se_w_per_kg
    assert 0.88 < hits / 200 < 0.99  # the SE is honest: ~95 % coverage


def test_change_pct_and_its_delta_method_se_by_hand():
    chg, se = change_pct(2.7, 0.05, 3.0, 0.06)
    assert chg == pytest.approx(-10.0)
    assert se == pytest.approx(90.0 * math.hypot(0.05 / 2.7, 0.06 / 3.0))
