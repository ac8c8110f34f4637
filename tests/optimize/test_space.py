"""The search space: bounds, the ordering constraint with the wrap, and bad input."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hipexo.control.config import ProfileParams
from hipexo.errors import InputError
from hipexo.optimize import make_optimizer
from hipexo.optimize.space import Space, parse_bounds, parse_params


def test_wrapped_onset_bound_maps_past_heel_strike():
    s = Space.build(["onset"], {"onset_pct": (95.0, 105.0)}, {"peak_pct": 20.0, "end_pct": 45.0})
    assert s.profile([0.7]).onset_pct == pytest.approx(2.0)  # 95 + 7 = 102 -> 2 % after heel strike
    assert s.profile([0.2]).onset_pct == pytest.approx(97.0)
    np.testing.assert_allclose(s.to_unit(ProfileParams(onset_pct=2.0, peak_pct=20.0)), [0.7])


def test_ordering_constraint_by_hand():
    s = Space.build(["peak", "end"], {"peak_pct": (5.0, 35.0), "end_pct": (10.0, 60.0)},
                    {"onset_pct": 90.0})
    assert not s.feasible([1.0, 0.0])  # peak 35, end 10: the fall would wrap round the stride
    assert s.feasible([0.5, 0.5])  # peak 20, end 35
    assert not s.feasible([0.5, 0.1])  # peak 20, end 15: end before peak
    x = s.repair([1.0, 0.0])
    assert s.feasible(x)


@st.composite
def spaces(draw):
    names = draw(st.lists(st.sampled_from(["onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg"]),
                          min_size=1, max_size=4, unique=True))
    bounds = {}
    for n in names:
        if n == "magnitude_nm_per_kg":
            lo = draw(st.floats(0.0, 0.2))
            bounds[n] = (lo, lo + draw(st.floats(0.01, 0.2)))
        else:
            lo = draw(st.floats(0.0, 110.0))
            bounds[n] = (lo, lo + draw(st.floats(2.0, 90.0)))
    try:
        return Space.build(names, bounds)
    except InputError:  # bounds that leave no feasible profile are refused: draw again
        from hypothesis import reject

        reject()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(space=spaces(), seed=st.integers(0, 10_000), name=st.sampled_from(["cma", "random", "grid", "bo"]))
def test_no_optimizer_ever_proposes_an_infeasible_candidate(space, seed, name):
    from hipexo.optimize.baselines import grid_space

    if name == "grid":
        space = grid_space(space)
    opt = make_optimizer(name, space, seed, **({"n_initial": 3} if name == "bo" else {}))
    rng = np.random.default_rng(seed)
    for i in range(7 if name == "bo" else 12):
        x = opt.ask()
        assert space.feasible(x)
        p = space.profile(x)  # a valid ProfileParams (its own validators ran)
        values = space.values(x)
        for n, lo, hi in zip(space.names, space.lo, space.hi, strict=True):
            assert lo - 1e-9 <= values[n] <= hi + 1e-9
        rise = (p.peak_pct - p.onset_pct) % 100.0
        fall = (p.end_pct - p.peak_pct) % 100.0
        assert rise >= space.min_span_pct - 1e-9 and fall >= space.min_span_pct - 1e-9
        assert rise + fall <= 100.0 - space.min_span_pct + 1e-9
        opt.tell(x, float(rng.normal()), 1.0, i / 12)
        assert space.feasible(opt.recommend())


@pytest.mark.parametrize(("call", "message"), [
    (lambda: Space.build(["end"], {"end_pct": (60.0, 40.0)}), "out of order"),
    (lambda: parse_params("onset,speed"), "unknown parameter 'speed'"),
    (lambda: parse_bounds("mag=0.1"), "NAME=LOW:HIGH"),
    (lambda: Space.build(["mag"], {"magnitude_nm_per_kg": (0.0, 0.6)}, mag_ceiling_nm_per_kg=0.45),
     "above the device ceiling"),
    (lambda: Space.build(["end"], {"end_pct": (0.0, 10.0)}, {"onset_pct": 90.0, "peak_pct": 17.0}),
     "no profile with onset before peak before end"),
])
def test_bad_space_input_is_one_line(call, message):
    with pytest.raises(InputError, match=message) as exc:
        call()
    assert "\n" not in str(exc.value)
