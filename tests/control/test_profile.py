import math

import numpy as np
import pytest
from pydantic import ValidationError

from hipexo.control.config import ControllerConfig, ProfileParams
from hipexo.control.profile import profile_spans, profile_torque

M = 7.183  # 0.11 Nm/kg x 65.3 kg


@pytest.mark.parametrize("end", [21.0, 35.0, 44.6, 49.0])
def test_zero_at_onset_peak_magnitude_zero_at_end(end):
    assert profile_torque(90.0, 90.0, 17.0, end, M) == pytest.approx(0.0, abs=1e-12)
    assert profile_torque(17.0, 90.0, 17.0, end, M) == pytest.approx(M, rel=1e-12)
    assert profile_torque(end, 90.0, 17.0, end, M) == pytest.approx(0.0, abs=1e-12)
    assert profile_torque(60.0, 90.0, 17.0, end, M) == 0.0


def test_hand_values_of_the_raised_cosine():
    # heel strike (s = 0) with onset 90 and peak 17: u = 10 of a 27 % rise
    assert profile_torque(0.0, 90.0, 17.0, 44.6, M) == pytest.approx(
        M / 2 * (1 - math.cos(math.pi * 10 / 27)), rel=1e-12
    )
    # halfway through the rise (u = 13.5) and the fall (17 + 13.8) the torque is M / 2
    assert profile_torque(103.5 - 100, 90.0, 17.0, 44.6, M) == pytest.approx(M / 2, rel=1e-12)
    assert profile_torque(17.0 + 27.6 / 2, 90.0, 17.0, 44.6, M) == pytest.approx(M / 2, rel=1e-12)


def test_continuous_and_wraps_around_heel_strike():
    s = np.linspace(0.0, 100.0, 200001)
    tau = np.array([profile_torque(x, 90.0, 17.0, 44.6, M) for x in s])
    # |d tau / ds| <= M pi / (2 min(R, F)) for raised-cosine segments: no jump anywhere
    bound = M * math.pi / (2 * 27.0) * (s[1] - s[0])
    assert np.max(np.abs(np.diff(tau))) <= bound * 1.0001
    # periodic: the stride end joins the next stride's start
    assert tau[0] == pytest.approx(tau[-1], abs=1e-12)
    assert profile_torque(99.999, 90, 17, 44.6, M) == pytest.approx(profile_torque(0.001, 90, 17, 44.6, M), abs=1e-3)


def test_profile_without_wrap():
    # onset 10, peak 30, end 60: R = 20, F = 30
    assert profile_spans(10.0, 30.0, 60.0) == (20.0, 30.0)
    assert profile_torque(20.0, 10.0, 30.0, 60.0, 2.0) == pytest.approx(1.0)
    assert profile_torque(5.0, 10.0, 30.0, 60.0, 2.0) == 0.0


@pytest.mark.parametrize(
    "onset, peak, end",
    [(17.0, 17.0, 44.6), (90.0, 17.0, 17.0), (10.0, 60.0, 20.0), (90.0, 17.0, 120.0)],
)
def test_invalid_spans_rejected(onset, peak, end):
    with pytest.raises(ValidationError):
        ProfileParams(onset_pct=onset, peak_pct=peak, end_pct=end)


def test_config_rejects_a_peak_above_the_fuse():
    with pytest.raises(ValidationError, match="fuse"):
        ControllerConfig(profile=ProfileParams(magnitude_nm_per_kg=0.5), body_mass_kg=100.0)
