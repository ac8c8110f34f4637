"""Steady-state estimators: exact on noise-free first-order data, unbiased under noise."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hipexo.analysis.steady_state import (
    fit_exponential_batch,
    steady_state_exponential,
    steady_state_mean,
)
from hipexo.errors import InputError

TAU = 42.0


def first_order(t, t0, y0, y_ss, tau=TAU):
    return y_ss + (y0 - y_ss) * np.exp(-(t - t0) / tau)


@settings(max_examples=150, deadline=None)
@given(
    y0=st.floats(20.0, 2000.0),
    y_ss=st.floats(20.0, 2000.0),
    t0=st.floats(-500.0, 5000.0),
    first_delay=st.floats(0.0, 6.0),
    intervals=st.lists(st.floats(0.8, 8.0), min_size=10, max_size=80),
)
def test_exponential_recovers_noise_free_asymptote(y0, y_ss, t0, first_delay, intervals):
    t = t0 + first_delay + np.concatenate([[0.0], np.cumsum(intervals)])
    y = first_order(t, t0, y0, y_ss)
    est = steady_state_exponential(t, y, t0_s=t0)
    assert est.value == pytest.approx(y_ss, rel=1e-6)
    assert est.y0 == pytest.approx(y0, rel=1e-6, abs=1e-6 * y_ss)
    # the batch solver (normal equations) is a second, independent implementation
    y_b, y0_b, _ = fit_exponential_batch(t[None, :], y[None, :], np.array([t0]))
    assert y_b[0] == pytest.approx(y_ss, rel=1e-6)


@pytest.mark.parametrize("y0, y_ss", [(100.0, 300.0), (300.0, 100.0), (250.0, 250.0)])
@pytest.mark.parametrize("interval", [1.3, 3.0, 6.1])
def test_exponential_parametrised_levels_and_timing(y0, y_ss, interval):
    rng = np.random.default_rng(3)
    t = 600.0 + np.cumsum(rng.uniform(0.5, 1.5, 200) * interval)
    t = t[t <= 720.0]
    y = first_order(t, 600.0, y0, y_ss)
    est = steady_state_exponential(t, y, t0_s=600.0)
    assert abs(est.value - y_ss) <= 1e-6 * y_ss
    assert est.curve(np.array([600.0]))[0] == pytest.approx(y0, rel=1e-6)


def test_fitted_tau_recovers_true_tau_and_matches_curve_fit():
    from scipy.optimize import curve_fit

    rng = np.random.default_rng(7)
    t = np.cumsum(rng.uniform(2.0, 4.0, 60))
    t = t[t <= 150.0]
    y = first_order(t, 0.0, 120.0, 310.0, tau=27.0)
    est = steady_state_exponential(t, y, t0_s=0.0, fit_tau=True)
    assert est.tau_fitted and est.tau_s == pytest.approx(27.0, rel=1e-4)
    assert est.value == pytest.approx(310.0, rel=1e-6)
    # with noise, compare with scipy's nonlinear fit of all three parameters
    noisy = y * (1 + 0.1 * rng.standard_normal(t.size))
    est = steady_state_exponential(t, noisy, t0_s=0.0, fit_tau=True)
    popt, _ = curve_fit(lambda tt, a, b, c: first_order(tt, 0.0, b, a, c), t, noisy,
                        p0=[300.0, 100.0, 40.0])
    assert est.value == pytest.approx(popt[0], rel=1e-4)
    assert est.tau_s == pytest.approx(popt[2], rel=1e-3)


def test_fixed_tau_standard_error_matches_monte_carlo():
    rng = np.random.default_rng(11)
    t = np.arange(1.5, 120.0, 3.0)
    truth = first_order(t, 0.0, 150.0, 280.0)
    sigma = 20.0
    values = [steady_state_exponential(t, truth + sigma * rng.standard_normal(t.size),
                                       t0_s=0.0) for _ in range(400)]
    sd = np.std([v.value for v in values], ddof=1)
    se = np.mean([v.se for v in values])
    assert se == pytest.approx(sd, rel=0.15)


def test_mean_of_final_two_minutes_by_hand():
    t = np.arange(0.0, 300.0, 10.0)  # 0, 10, ..., 290
    y = t.copy()
    est = steady_state_mean(t, y)  # final 120 s before 290, (170, 290]: breaths 180..290
    assert est.value == pytest.approx(235.0)
    assert est.n_breaths == 12
    est = steady_state_mean(t, y, end_s=200.0)  # (80, 200]: 90..200
    assert est.value == pytest.approx(145.0)


def test_mean_refuses_short_trials_and_exp_needs_breaths():
    t = np.arange(0.0, 100.0, 3.0)
    with pytest.raises(InputError, match="mean method needs"):
        steady_state_mean(t, t)
    with pytest.raises(InputError, match="breaths after the transition"):
        steady_state_exponential(t[:3], t[:3])


def _bouts(n_bouts, rng, noise_cv):
    """2-minute bouts after a step, breath times jittered, white noise per breath."""
    intervals = rng.lognormal(np.log(3.0), 0.2, size=(n_bouts, 60))
    t = np.cumsum(intervals, axis=1)
    mask = t <= 120.0
    rest_w, walk_w = 90.0, 270.0  # ~1.4 and ~4.1 W/kg at 65 kg; net 180 W
    y0 = rng.uniform(0.6, 0.95, size=(n_bouts, 1)) * walk_w  # stepping up from an easier level
    truth = first_order(t, 0.0, y0, walk_w)
    y = truth * (1 + noise_cv * rng.standard_normal(t.shape))
    return t, np.where(mask, y, np.nan), mask, walk_w, walk_w - rest_w, y0


def test_exponential_bias_under_10pct_noise_below_1pct_of_net():
    rng = np.random.default_rng(2024)
    t, y, mask, walk_w, net_w, y0 = _bouts(500, rng, 0.10)
    y_ss, _, _ = fit_exponential_batch(t, y, np.zeros(500), mask=mask)
    bias = np.mean(y_ss) - walk_w
    se = np.std(y_ss, ddof=1) / np.sqrt(500)
    print(f"exp bias {bias:.3f} W = {100 * bias / net_w:.3f} % of net, SE {se:.3f} W")
    assert abs(bias) < 0.01 * net_w
    # the test has power: the 2-min mean on the same bouts misses by far more than 1 %
    means = np.nanmean(y, axis=1)
    print(f"2-min mean bias {np.mean(means) - walk_w:.2f} W")
    assert abs(np.mean(means) - walk_w) > 0.05 * net_w


def test_batch_matches_scalar_fit_on_noisy_bouts():
    rng = np.random.default_rng(5)
    t, y, mask, *_ = _bouts(20, rng, 0.10)
    y_ss, y0, _ = fit_exponential_batch(t, y, np.zeros(20), mask=mask)
    for k in range(20):
        est = steady_state_exponential(t[k][mask[k]], y[k][mask[k]], t0_s=0.0)
        assert y_ss[k] == pytest.approx(est.value, rel=1e-9)
        assert y0[k] == pytest.approx(est.y0, rel=1e-9)
