"""The drift model of the magnitude optimum and the population prior, against known truths:
hand values of the law, a fit recovering a known synthetic drift, and a session on a
synthetic wearer whose magnitude optimum drifts by a known law (the trained optimum is the
truth the drift-model session must find and the plain session misses)."""

import math

import numpy as np
import pytest

from hipexo.control.config import ProfileParams
from hipexo.optimize import make_optimizer
from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.drift import DriftModel, fit_drift
from hipexo.optimize.loop import LoopConfig, Measurement, run_session
from hipexo.optimize.prior import load_prior, unit_prior
from hipexo.optimize.space import Space
from hipexo.optimize.transition import BoutEstimate


def test_drift_law_by_hand():
    d = DriftModel(tau_s=1000.0, naive_fraction=0.6)
    assert d.fraction(0.0) == pytest.approx(0.6)
    assert d.fraction(1000.0) == pytest.approx(1.0 - 0.4 / math.e)
    assert d.fraction(1e7) == pytest.approx(1.0)
    # experience before the session counts: 500 s before + 500 s now = 1000 s
    assert DriftModel(1000.0, 0.6, prior_assisted_s=500.0).fraction(500.0) == pytest.approx(d.fraction(1000.0))
    p = d.now(ProfileParams(onset_pct=85.0, peak_pct=20.0, end_pct=55.0, magnitude_nm_per_kg=0.2), 0.0)
    assert p.magnitude_nm_per_kg == pytest.approx(0.12) and p.end_pct == 55.0  # timings untouched
    assert d.now(ProfileParams(magnitude_nm_per_kg=0.2), 0.0, floor_nm_per_kg=0.15).magnitude_nm_per_kg == 0.15
    assert d.now(ProfileParams(magnitude_nm_per_kg=0.0), 0.0).magnitude_nm_per_kg == 0.0  # Power-Off stays off


def test_fit_recovers_a_known_synthetic_drift():
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 3 * 3600.0, 12)
    m_inf, f0, tau = 0.21, 0.7, 2400.0
    m = m_inf * (1 - (1 - f0) * np.exp(-t / tau)) + rng.normal(0.0, 0.002, t.size)
    fm, ff, ft = fit_drift(t, m)
    assert fm == pytest.approx(m_inf, abs=0.006)
    assert ff == pytest.approx(f0, abs=0.04)
    assert ft == pytest.approx(tau, rel=0.25)
    with pytest.raises(ValueError):
        fit_drift([0.0, 1.0], [0.1, 0.2])


M_INF, F0, TAU = 0.20, 0.70, 2000.0  # the synthetic wearer's trained optimum and its drift


class DriftingWearer:
    """Cost = 40 ((m - m*(t)) / 0.1)^2 - 12 % of Power-Off, m*(t) drifting by the law above,
    each bout's estimate with a 0.3 % SE (a measurement source for `run_session`)."""

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        self.assisted_s = 0.0

    def measure(self, desired, bout_s, index):
        net = 3.0
        if desired is not None:
            m_star = M_INF * (1 - (1 - F0) * math.exp(-(self.assisted_s + 0.5 * bout_s) / TAU))
            cost = 40.0 * ((desired.magnitude_nm_per_kg - m_star) / 0.1) ** 2 - 12.0
            net = 3.0 * (1.0 + (cost + self.rng.normal(0.0, 0.3)) / 100.0)
            self.assisted_s += bout_s
        return Measurement(BoutEstimate(net, 0.009, 30, 0.0, bout_s), bout_s, desired)

    def restore(self, state):
        pass


@pytest.mark.parametrize("name", ["cma", "bo"])
def test_a_drift_model_session_finds_the_trained_magnitude(name):
    space = Space.build(["mag"], {"magnitude_nm_per_kg": (0.02, 0.30)})
    found = {}
    for adaptation in ("drift", "remeasure"):
        cfg = LoopConfig(budget_s=40 * 60.0, policy=BoutPolicy(bout_s=120.0), adaptation=adaptation,
                         drift_model=DriftModel(TAU, F0))
        opt = make_optimizer(name, space, 5, prior=False)
        rows, _ = run_session(space, opt, DriftingWearer(5), cfg)
        found[adaptation] = space.profile(opt.recommend()).magnitude_nm_per_kg
        if adaptation == "drift":  # every bout commanded the fraction the wearer needed then
            t = 0.0
            for r in rows[1:]:
                inc = r["x"][0] * 0.28 + 0.02
                now = inc * DriftModel(TAU, F0).fraction(t + 0.5 * r["bout_s"])
                assert r["magnitude_nm_per_kg"] == pytest.approx(max(now, 0.02))  # never below the box
                t += r["bout_s"]
    # the trained optimum is 0.20; the plain session's best is the optimum it walked through
    # (m*(t) rose from 0.14 to 0.19 over its 40 minutes)
    assert found["drift"] == pytest.approx(M_INF, abs=0.01), found
    assert abs(found["remeasure"] - M_INF) > 0.01, found  # outside the tolerance above


def test_prior_in_a_space_unit_cube_by_hand():
    prior = load_prior()
    space = Space.build(["end", "mag"], {"end_pct": (35.0, 69.0), "magnitude_nm_per_kg": (0.0, 0.30)})
    mean, sd = unit_prior(space)
    assert mean == pytest.approx([(prior["mean"]["end_pct"] - 35.0) / 34.0, prior["mean"]["magnitude_nm_per_kg"] / 0.3])
    assert sd == pytest.approx([prior["sd"]["end_pct"] / 34.0, prior["sd"]["magnitude_nm_per_kg"] / 0.3])
    # the prior lies inside the participant model's deliverable box, with a spread of people
    assert 0.0 < mean.min() and mean.max() < 1.0 and np.all(sd > 0.0) and prior["simulated"] is True


def test_cma_and_bo_start_at_the_prior_and_without_it_at_the_centre():
    space = Space.build(["end", "mag"], {"end_pct": (35.0, 69.0), "magnitude_nm_per_kg": (0.0, 0.30)})
    mean, _ = unit_prior(space)
    assert np.allclose(make_optimizer("bo", space, 1, prior=True).ask(), mean)
    assert np.allclose(make_optimizer("cma", space, 1, prior=True).es.mean, mean)
    # no prior unless one is given: the box's anchor and Sobol points
    assert np.allclose(make_optimizer("cma", space, 1).es.mean, space.anchor())
    assert not np.allclose(make_optimizer("bo", space, 1).ask(), mean)
