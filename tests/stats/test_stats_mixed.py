"""The mixed model against truths that do not use statsmodels.

Reference: an independent profile-likelihood implementation of the random-intercept model
with dense matrices (numpy/scipy only): for a variance ratio g = tau^2/sigma^2,
V = blockdiag(I + g 11'), beta(g) = GLS, sigma^2(g) profiled out, the ML or REML criterion
maximised over g >= 0 by a bounded scalar search. Plus the one-way ANOVA closed form of a
balanced intercept-only model, and known generating coefficients.
"""

import numpy as np
import pandas as pd
import pytest
from scipy import optimize, stats

from hipexo.errors import InputError
from hipexo.stats.mixed import DF_METHOD, FULL_TERMS, fit_mixed
from hipexo.stats.stepwise import backward_eliminate

TIM = np.array([21.0, 28.0, 35.0, 42.0, 49.0])
MAG = np.array([0.06, 0.12])


def _reference_fit(y, x, groups, reml):
    """(beta, se, sigma2, tau2, loglik) by dense profile likelihood; no statsmodels."""
    n, p = x.shape
    ids = np.unique(groups)
    z = (groups[:, None] == ids[None, :]).astype(float)  # (n, k) indicator matrix

    def parts(g):
        v = np.eye(n) + g * z @ z.T
        vi = np.linalg.inv(v)
        xtvx = x.T @ vi @ x
        beta = np.linalg.solve(xtvx, x.T @ vi @ y)
        r = y - x @ beta
        q = float(r @ vi @ r)
        logdet_v = np.linalg.slogdet(v)[1]
        if reml:
            s2 = q / (n - p)
            ll = -0.5 * ((n - p) * np.log(2 * np.pi * s2) + logdet_v
                         + np.linalg.slogdet(xtvx)[1] + (n - p))
        else:
            s2 = q / n
            ll = -0.5 * (n * np.log(2 * np.pi * s2) + logdet_v + n)
        return beta, s2, ll, xtvx

    res = optimize.minimize_scalar(lambda lg: -parts(np.exp(lg))[2], bounds=(-20, 8),
                                   method="bounded", options={"xatol": 1e-12})
    g = np.exp(res.x)
    if parts(0.0)[2] >= parts(g)[2]:
        g = 0.0
    beta, s2, ll, xtvx = parts(g)
    se = np.sqrt(np.diag(s2 * np.linalg.inv(xtvx)))
    return beta, se, s2, g * s2, ll


def _study_like(n_participants, coefs, sd_u, sd_e, seed, jitter=True):
    """Ten conditions per participant; y from the given {term: coefficient}."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n_participants):
        u = rng.normal(0, sd_u)
        for m in MAG:
            for t in TIM:
                # delivered values differ a little from desired ones, participant by participant
                tt = t + (rng.normal(0, 1.2) if jitter else 0.0)
                mm = m + (rng.normal(0, 0.005) if jitter else 0.0)
                mean = (coefs.get("Mag:Tim2", 0) * mm * tt**2 + coefs.get("Mag:Tim", 0) * mm * tt
                        + coefs.get("Mag", 0) * mm + coefs.get("(Intercept)", 0))
                rows.append({"participant": f"P{i:02d}", "Mag": mm, "Tim": tt,
                             "y": mean + u + rng.normal(0, sd_e)})
    return pd.DataFrame(rows)


@pytest.mark.parametrize("reml", [True, False])
def test_statsmodels_fit_matches_independent_profile_likelihood(reml):
    d = _study_like(10, {"Mag:Tim": -1.68, "Mag": 20.0, "(Intercept)": 1.0}, 6.0, 5.0, seed=3)
    fit = fit_mixed(d, FULL_TERMS, reml=reml)
    x = np.column_stack([d.Mag * d.Tim**2, d.Mag * d.Tim, d.Mag, np.ones(len(d))])
    beta, se, s2, tau2, ll = _reference_fit(d.y.to_numpy(), x, d.participant.to_numpy(), reml)
    got = np.array([fit.coefficients[t] for t in FULL_TERMS])
    got_se = np.array([fit.se[t] for t in FULL_TERMS])
    np.testing.assert_allclose(got, beta, rtol=1e-6)  # DESIGN §9 asks 1e-4 vs lme4
    np.testing.assert_allclose(got_se, se, rtol=1e-6)
    assert fit.sigma2_residual == pytest.approx(s2, rel=1e-5)
    assert fit.tau2_participant == pytest.approx(tau2, rel=1e-4)
    # ML log-likelihoods feed the LR tests; the REML one is reported and compared with lme4 and
    # fitlme: both must be the exact Gaussian criterion on the data's scale (the fit scales
    # the design columns internally, which shifts the REML value unless taken back out).
    assert fit.loglik == pytest.approx(ll, abs=1e-6)
    # t-tests with residual df, as fitlme
    assert fit.df == len(d) - 4 and fit.df_method == DF_METHOD
    t = got / got_se
    np.testing.assert_allclose([fit.p_values[k] for k in FULL_TERMS],
                               2 * stats.t.sf(np.abs(t), len(d) - 4), rtol=1e-9)


def test_balanced_intercept_only_model_equals_one_way_anova():
    # Balanced one-way random effects: REML = ANOVA estimators when MSB > MSW (Searle 1992).
    rng = np.random.default_rng(7)
    k, m = 12, 6
    y = np.repeat(rng.normal(0, 2.0, k), m) + rng.normal(5.0, 1.0, k * m)
    d = pd.DataFrame({"participant": np.repeat(np.arange(k), m), "y": y})
    fit = fit_mixed(d, ("(Intercept)",))
    groups = y.reshape(k, m)
    msw = np.sum((groups - groups.mean(1, keepdims=True)) ** 2) / (k * (m - 1))
    msb = m * np.sum((groups.mean(1) - y.mean()) ** 2) / (k - 1)
    assert fit.coefficients["(Intercept)"] == pytest.approx(y.mean(), rel=1e-9)
    assert fit.sigma2_residual == pytest.approx(msw, rel=1e-5)
    assert fit.tau2_participant == pytest.approx((msb - msw) / m, rel=1e-4)
    assert fit.se["(Intercept)"] == pytest.approx(np.sqrt(msb / (k * m)), rel=1e-5)


def test_recovers_known_coefficients():
    # Tiny noise: the estimates must land on the generating values.
    truth = {"Mag:Tim2": 0.02, "Mag:Tim": -1.68, "Mag": 10.0, "(Intercept)": 3.0}
    d = _study_like(10, truth, sd_u=2.0, sd_e=0.01, seed=11)
    fit = fit_mixed(d, FULL_TERMS)
    for term, value in truth.items():
        assert fit.coefficients[term] == pytest.approx(value, abs=4 * fit.se[term])
    for term in ("Mag:Tim2", "Mag:Tim", "Mag"):  # within-participant terms: close recovery
        assert fit.coefficients[term] == pytest.approx(truth[term], rel=0.05)
    # the intercept's SE is that of a mean of 10 participant offsets: ~ tau / sqrt(10)
    assert fit.se["(Intercept)"] == pytest.approx(np.sqrt(fit.tau2_participant / 10), rel=0.05)
    assert fit.tau2_participant == pytest.approx(4.0, rel=0.8)  # 10 draws of u: loose
    assert fit.sigma2_residual == pytest.approx(1e-4, rel=0.3)


def test_paper_noise_level_recovers_interaction_within_its_se():
    truth = {"Mag:Tim": -1.68}
    d = _study_like(10, truth, sd_u=8.0, sd_e=5.0, seed=5)
    res = backward_eliminate(d)
    assert "Mag:Tim" in res.final.terms
    c, se = res.final.coefficients["Mag:Tim"], res.final.se["Mag:Tim"]
    assert abs(c - -1.68) < 3 * se and res.final.p_values["Mag:Tim"] < 0.05


def test_backward_elimination_drops_a_term_without_effect_and_lr_matches_reference():
    truth = {"Mag:Tim": -1.68, "(Intercept)": 5.0}
    d = _study_like(12, truth, sd_u=3.0, sd_e=1.0, seed=2)
    res = backward_eliminate(d)
    assert "Mag:Tim2" in res.dropped and "Mag:Tim" in res.final.terms
    assert "(Intercept)" in res.final.terms and res.final.reml
    # the first step's LR statistic for Mag:Tim2 equals the reference's ML likelihood ratio
    step1 = {s.term: s for s in res.steps if s.step == 1}
    x_full = np.column_stack([d.Mag * d.Tim**2, d.Mag * d.Tim, d.Mag, np.ones(len(d))])
    g = d.participant.to_numpy()
    ll_full = _reference_fit(d.y.to_numpy(), x_full, g, reml=False)[4]
    ll_red = _reference_fit(d.y.to_numpy(), x_full[:, 1:], g, reml=False)[4]
    assert step1["Mag:Tim2"].lr_statistic == pytest.approx(2 * (ll_full - ll_red), abs=1e-5)
    assert step1["Mag:Tim2"].p_value == pytest.approx(
        stats.chi2.sf(2 * (ll_full - ll_red), 1), abs=1e-6)
    # every term left is significant by its LR test at the last step
    last = max(s.step for s in res.steps)
    assert all(s.p_value <= 0.05 for s in res.steps if s.step == last and not s.dropped)


def test_bad_input_is_one_line_input_error():
    d = pd.DataFrame({"participant": [1, 1, 1], "Mag": [0.1, 0.2, 0.3], "y": [1.0, 2.0, 3.0]})
    with pytest.raises(InputError, match="two participants"):
        fit_mixed(d, ("Mag", "(Intercept)"))
    d2 = pd.DataFrame({"participant": [1, 1, 2, 2], "Mag": [0.1, 0.1, 0.1, 0.1], "y": [1.0, 2, 3, 4]})
    with pytest.raises(InputError, match="collinear"):
        fit_mixed(d2, ("Mag", "(Intercept)"))
    with pytest.raises(InputError, match="no column"):
        fit_mixed(d2, ("Tim", "(Intercept)"))


def test_hierarchy_tests_the_quadratic_before_the_linear_timing_term():
    truth = {"Mag:Tim": -1.68}
    d = _study_like(10, truth, sd_u=8.0, sd_e=5.0, seed=5)
    hier = backward_eliminate(d)
    first = [s.term for s in hier.steps if s.step == 1]
    assert "Mag:Tim" not in first and "Mag:Tim2" in first  # protected while Mag:Tim2 is in
    plain = backward_eliminate(d, hierarchy={})
    assert "Mag:Tim" in [s.term for s in plain.steps if s.step == 1]
    # each step's dropped term is the one with the largest LR p among the candidates
    for res in (hier, plain):
        for k in {s.step for s in res.steps}:
            tests = [s for s in res.steps if s.step == k]
            if any(s.dropped for s in tests):
                worst = max(tests, key=lambda s: s.p_value)
                assert worst.dropped and worst.p_value > 0.05
