"""The desired -> delivered map against fresh 1 kHz twin trials (the independent truth)."""

import numpy as np
import pytest

from hipexo.control.config import ProfileParams
from hipexo.optimize.delivery import delivered_from_curve, load_map, measure_on_twin, rise_fit_onset


def raised_cosine(onset, peak, end, m, n=101):
    from hipexo.control.profile import profile_torque

    return np.array([profile_torque(s, onset, peak, end, m) for s in np.linspace(0, 100, n)])


def test_delivered_timings_of_a_perfectly_tracked_profile_are_the_programmed_ones():
    d = delivered_from_curve(raised_cosine(90.0, 17.0, 44.6, 7.0, n=1001), 70.0)
    assert d["onset_pct"] % 100 == pytest.approx(90.0, abs=0.05)
    assert d["peak_pct"] == pytest.approx(17.0, abs=0.05)
    assert d["end_pct"] == pytest.approx(44.6, abs=0.05)
    assert d["magnitude_nm_per_kg"] == pytest.approx(0.1, abs=1e-6)
    assert rise_fit_onset(raised_cosine(10.0, 40.0, 60.0, 1.0, n=1001)) == pytest.approx(10.0, abs=0.05)


@pytest.mark.parametrize("profile", [
    ProfileParams(onset_pct=85.0, peak_pct=22.0, end_pct=55.0, magnitude_nm_per_kg=0.18),
    ProfileParams(onset_pct=95.0, peak_pct=28.0, end_pct=62.0, magnitude_nm_per_kg=0.09),
])
def test_the_map_predicts_a_fresh_twin_trial(profile):
    m = load_map()
    pred = m(profile)
    got = measure_on_twin(profile, seed=123)
    sd = m.resid_sd  # onset, rise, fall, magnitude
    assert (got["onset_pct"] - pred.onset_pct + 50) % 100 - 50 == pytest.approx(0.0, abs=3 * sd[0] + 0.5)
    assert got["magnitude_nm_per_kg"] == pytest.approx(pred.magnitude_nm_per_kg, abs=3 * sd[3] + 0.005)
    fall = (got["end_pct"] - got["peak_pct"]) % 100
    assert fall == pytest.approx((pred.end_pct - pred.peak_pct) % 100, abs=3 * sd[2] + 0.5)
    # and the twin does change the profile: the map is not the identity
    assert abs(pred.magnitude_nm_per_kg - profile.magnitude_nm_per_kg) > 0.002 or \
        abs(pred.onset_pct - profile.onset_pct) > 1.0
