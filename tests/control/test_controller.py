import numpy as np
import pytest

from hipexo.control.config import ControllerConfig, ProfileParams
from hipexo.io.logfile import signal_names


def test_assistance_fades_in_over_one_stride_to_the_profile(walker):
    w = walker()
    rec = w.run(9.0)
    t, tau = rec["t"], rec["tau"][:, 0]
    on = t[rec["assist"][:, 0] > 0][0]
    # first stride after onset: faded; strides after: the full 7.183 Nm peak
    assert tau[(t > on) & (t < on + 1.0)].max() < 0.9 * 7.183
    assert tau[t > on + 1.2].max() == pytest.approx(0.11 * 65.3, rel=2e-3)


def test_set_profile_cross_fades_over_one_stride(walker):
    w = walker()
    w.run(7.0)
    old_peak = 0.11 * 65.3
    w.c.set_profile(ProfileParams(magnitude_nm_per_kg=0.06))
    rec = w.run(4.0)
    t, tau = rec["t"], rec["tau"][:, 0]
    new_peak = 0.06 * 65.3
    # continuous through the switch: no tick-to-tick jump beyond the profile's own slope
    assert np.max(np.abs(np.diff(tau))) < old_peak * np.pi / (2 * 27) * (100 / 1.1) * 1e-3 * 1.5
    # after one stride the new profile holds
    assert tau[t > t[0] + 1.2].max() == pytest.approx(new_peak, rel=2e-3)
    assert new_peak < tau[t < t[0] + 1.1].max() <= old_peak


def test_ramp_down_reaches_zero_and_keeps_tracking_zero_torque(walker):
    w = walker()
    w.run(7.0)
    w.c.ramp_down(0.5)
    rec = w.run(2.0)
    t = rec["t"]
    late = t > t[0] + 0.5
    assert np.all(rec["tau"][late] == 0.0) and not rec["assist"][late].any()
    # transparent: still commanding the force for zero net torque, no fault
    assert not w.c.fault.any() and np.all(rec["force"][late] > 0)


def test_snapshot_uses_log_signal_names(walker):
    w = walker()
    w.run(0.01)
    snap = w.c.snapshot()
    assert set(snap) == set(signal_names())
    assert snap["desired_force_n_r"] == pytest.approx(w.c.desired_force_n[0])


def test_gain_scale_maps_device_gains_to_si():
    p = ControllerConfig(kp=95, ki=0.01, kd=0.1, gain_scale=5e-4).to_params()
    from hipexo.control import state as S

    assert p[S.P_KP] == pytest.approx(0.0475) and p[S.P_KI] == pytest.approx(5e-6)
    assert p[S.P_KD] == pytest.approx(5e-5)
    assert p[S.P_I_MAX] == pytest.approx(0.6 / 5e-6)


@pytest.mark.parametrize(
    "kwargs",
    [{"kp": float("inf")}, {"gain_scale": float("inf")}, {"kd": float("nan")},
     {"profile": {"magnitude_nm_per_kg": float("nan")}}],
)  # fmt: skip
def test_non_finite_settings_are_rejected(kwargs):
    # an infinite gain times a zero force error is NaN: it must never reach the motor
    with pytest.raises(ValueError, match="finite"):
        ControllerConfig(**kwargs)
