"""Heel strikes and toe-offs on synthetic GRF whose threshold crossings are known exactly."""

import numpy as np
import pytest
import synthetic_gait as gait  # tests/analysis helper (the analytic truth)
from scipy.optimize import brentq

from hipexo.analysis.events import contact_events, heel_strikes
from hipexo.errors import InputError

DT = 0.001


def _true_crossings(threshold):
    """Exact times where the right vertical GRF crosses `threshold` (root finding)."""
    def f(t):
        return gait.leg_forces(t)[0][0, 1] - threshold

    hs, to = [], []
    for k in range(1, 10):
        base = k * gait.T
        hs.append(brentq(f, base + 1e-9, base + gait.DS))  # rising in the first double support
        to.append(brentq(f, base + 0.5 * gait.T, base + 0.5 * gait.T + gait.DS - 1e-9))
    return np.array(hs), np.array(to)


@pytest.mark.parametrize("offset", [0.0, 0.37 * DT, 0.81 * DT])
def test_events_within_one_sample_and_interpolated_far_better(offset):
    t = np.arange(0.8, 9.9 * gait.T, DT) + offset  # starts in swing, ends after toe-off 9
    fz = gait.leg_forces(t)[0][:, 1]
    true_hs, true_to = _true_crossings(20.0)
    ev = contact_events(t, fz, 20.0)
    np.testing.assert_array_less(-1e-12, ev.heel_strikes_s - true_hs)  # first sample at/after
    np.testing.assert_array_less(ev.heel_strikes_s - true_hs, DT)
    np.testing.assert_array_less(-1e-12, ev.toe_offs_s - true_to)
    np.testing.assert_array_less(ev.toe_offs_s - true_to, DT)
    fine = contact_events(t, fz, 20.0, interpolate=True)
    assert np.max(np.abs(fine.heel_strikes_s - true_hs)) < 0.02 * DT
    assert np.max(np.abs(fine.toe_offs_s - true_to)) < 0.02 * DT


def test_chatter_dips_and_spikes_do_not_make_events():
    t = np.arange(0, 3, DT)
    fz = np.where((t % 1.0) < 0.6, 700.0, 0.0)
    fz[(t > 1.0) & (t < 1.003)] = np.array([25.0, 5.0, 30.0])[: np.sum((t > 1.0) & (t < 1.003))]  # chatter
    fz[(t > 1.3) & (t < 1.34)] = 0.0  # 40 ms dropout in stance
    fz[(t > 1.8) & (t < 1.83)] = 300.0  # 30 ms spike in swing
    ev = contact_events(t, fz)
    np.testing.assert_allclose(ev.heel_strikes_s, [1.0, 2.0], atol=1.5 * DT)
    np.testing.assert_allclose(ev.toe_offs_s, [0.6, 1.6, 2.6], atol=1.5 * DT)


def test_no_heel_strike_in_constant_stance_and_bad_input():
    t = np.arange(0, 2, DT)
    assert heel_strikes(t, np.full_like(t, 700.0)).size == 0
    with pytest.raises(InputError, match="NaN"):
        heel_strikes(t, np.where(t > 1, np.nan, 0.0))
    with pytest.raises(InputError, match="equally long"):
        heel_strikes(t, t[:-1])
