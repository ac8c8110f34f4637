import numpy as np
import pytest

from hipexo.analysis.tracking import (
    between_stride_rmse,
    complete_strides,
    delivered_peak_and_end,
    end_timing_fall_fit,
    end_timing_threshold,
    oscillation_level,
    profile_rmse,
    tracking_metrics,
    within_stride_rmse,
)
from hipexo.control.profile import profile_torque
from hipexo.errors import InputError


def _profile(end, n=101, m=7.0):
    return np.array([profile_torque(s, 90.0, 17.0, end, m) for s in np.linspace(0, 100, n)])


def test_rmse_of_a_sinusoidal_error_is_amplitude_over_root_two():
    x = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    desired = np.tile(np.sin(x), (5, 1))
    actual = desired + 0.8 * np.sin(7 * x)
    assert within_stride_rmse(actual, desired) == pytest.approx(0.8 / np.sqrt(2), rel=1e-9)


def test_between_stride_rmse_zero_when_each_stride_has_the_desired_mean():
    rng = np.random.default_rng(0)
    desired = np.tile(_profile(44.6), (8, 1))
    err = rng.normal(size=desired.shape)
    err -= err.mean(axis=1, keepdims=True)  # zero-mean error in every stride
    assert between_stride_rmse(desired + err, desired) == pytest.approx(0.0, abs=1e-12)
    assert within_stride_rmse(desired + err, desired) > 0.5
    # a constant 0.3 Nm offset in every stride: between-stride RMSE = 0.3
    assert between_stride_rmse(desired + 0.3, desired) == pytest.approx(0.3)
    assert profile_rmse(desired + err, desired) == pytest.approx(np.sqrt(np.mean(err.mean(0) ** 2)))


def test_oscillation_level_of_a_30_hz_sine():
    fs, T, A = 1000.0, 1.1, 2.0
    t = np.arange(0, 20 * T, 1 / fs)
    hs = np.arange(0, t[-1], T)
    e = A * np.sin(2 * np.pi * 30 * t)
    assert oscillation_level(t, e, hs) == pytest.approx(A**2 * T / 2, rel=0.02)
    slow = A * np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 4.5 * t) + 1.0
    assert oscillation_level(t, slow, hs) < 1e-3 * A**2 * T / 2


@pytest.mark.parametrize("end", [21.0, 28.0, 35.0, 44.6, 49.0])
def test_end_timing_of_a_perfectly_tracked_profile(end):
    curve = _profile(end, n=1001)
    assert end_timing_fall_fit(curve) == pytest.approx(end, abs=0.05)
    # threshold rule: a raised-cosine fall of F crosses 5 % at peak + F acos(-0.9) / pi
    fall = end - 17.0
    assert end_timing_threshold(curve) == pytest.approx(17.0 + fall * np.arccos(-0.9) / np.pi, abs=0.05)


def test_end_timing_follows_a_delay():
    curve = _profile(44.6, n=1001)
    shifted = np.roll(curve, 30)  # 3 % of stride later
    assert end_timing_fall_fit(shifted) == pytest.approx(47.6, abs=0.05)
    mag, end = delivered_peak_and_end(np.tile(shifted, (3, 1)), 70.0, method="threshold")
    assert mag == pytest.approx(7.0 / 70.0) and end == pytest.approx(20 + 27.6 * np.arccos(-0.9) / np.pi, abs=0.05)


def test_tracking_metrics_on_a_time_series():
    t = np.arange(0, 12.0, 1e-3)
    hs = np.arange(0.05, 12.0, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    desired = np.array([profile_torque(s, 90.0, 17.0, 44.6, 7.0) for s in pct])
    actual = desired + 0.5
    ok = complete_strides(t, t > 2.0, hs)
    assert ok.sum() == hs.size - 1 - 2  # strides starting at 0.05 and 1.15 s are left out
    m = tracking_metrics(t, actual, desired, hs, 70.0, ok)
    assert m["within_stride_rmse_nm"] == pytest.approx(0.5, rel=1e-6)
    assert m["between_stride_rmse_nm"] == pytest.approx(0.5, rel=1e-6)
    assert m["within_stride_rmse_pct"] == pytest.approx(100 * 0.5 / 7.0, rel=1e-3)
    assert m["oscillation_level"] < 1e-6
    assert m["strides"] == ok.sum()


def test_metrics_from_a_log_find_heel_strikes_in_the_grf():
    # a synthetic log: stance GRF 800 N for the first 60 % of each 1.1 s stride, a constant
    # 0.5 Nm error, assistance off for the first 2 s -> every metric known by hand
    from hipexo.analysis.tracking import log_tracking_metrics

    t = np.arange(0, 12.0, 1e-3)
    hs = np.arange(0.05, 12.0, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    desired = np.array([profile_torque(s, 90.0, 17.0, 44.6, 7.0) for s in pct])
    signals = {"t_s": t, "desired_torque_nm_r": desired, "actual_torque_nm_r": desired + 0.5,
               "grf_vertical_n_r": np.where((t >= hs[0]) & (pct < 60.0), 800.0, 0.0),
               "assist_on_r": (t > 2.0).astype(np.uint8), "fault_r": np.zeros(t.size, np.int8)}
    m = log_tracking_metrics(signals, 70.0, legs="r")["r"]
    assert m["strides"] == hs.size - 1 - 2
    assert m["within_stride_rmse_nm"] == pytest.approx(0.5, rel=1e-6)
    assert m["between_stride_rmse_nm"] == pytest.approx(0.5, rel=1e-6)
    assert m["actual_peak_magnitude_nm_per_kg"] == pytest.approx(7.5 / 70.0, rel=1e-3)
    with pytest.raises(InputError, match="grf_vertical_n_l"):
        log_tracking_metrics({k.replace("_r", "_l"): v for k, v in signals.items()
                              if not k.startswith("grf")}, 70.0, legs="l")
