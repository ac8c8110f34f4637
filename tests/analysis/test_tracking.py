import numpy as np
import pytest

from hipexo.analysis.tracking import (
    between_stride_rmse,
    complete_strides,
    delivered_peak_and_end,
    end_timing_fall_fit,
    end_timing_threshold,
    oscillation_level,
    oscillation_levels,
    profile_rmse,
    tracking_metrics,
    within_stride_rmse,
)
from hipexo.control.profile import profile_torque
from hipexo.errors import InputError


def _profile(end, n=101, m=7.0):
    return np.array([profile_torque(s, 90.0, 17.0, end, m) for s in np.linspace(0, 100, n)])


# Per-stride offsets c_i plus a sine of amplitude A inside every stride: by hand,
#   within  = mean_i sqrt(c_i^2 + A^2 / 2)   (each stride's own RMS, then the mean)
#   between = sqrt(mean_i c_i^2)             (RMS of the stride-mean errors)
#   profile = sqrt(mean(c)^2 + A^2 / 2)      (RMS of the stride-averaged error curve)
# The offsets differ, so a pooled RMS over all samples (sqrt(mean c^2 + A^2/2)) or a mean
# absolute stride-mean error (mean |c_i|) give other numbers.
OFFSETS = np.array([0.1, -0.6, 0.3, 1.2, -0.2])
A = 0.8


def _strides_with_known_errors(points=1000):
    x = np.linspace(0, 2 * np.pi, points, endpoint=False)
    desired = np.tile(np.sin(x), (OFFSETS.size, 1))
    actual = desired + OFFSETS[:, None] + A * np.sin(7 * x)
    return actual, desired


def test_within_stride_rmse_is_the_mean_of_each_strides_rms():
    actual, desired = _strides_with_known_errors()
    truth = np.mean(np.sqrt(OFFSETS**2 + A**2 / 2))
    assert within_stride_rmse(actual, desired) == pytest.approx(truth, rel=1e-9)
    pooled = np.sqrt(np.mean(OFFSETS**2) + A**2 / 2)
    assert abs(truth - pooled) > 0.02  # the data tell the two definitions apart


def test_between_stride_rmse_is_the_rms_of_the_stride_mean_errors():
    actual, desired = _strides_with_known_errors()
    truth = np.sqrt(np.mean(OFFSETS**2))
    assert between_stride_rmse(actual, desired) == pytest.approx(truth, rel=1e-9)
    assert abs(truth - np.mean(np.abs(OFFSETS))) > 0.05  # not a mean absolute error
    assert profile_rmse(actual, desired) == pytest.approx(
        np.sqrt(OFFSETS.mean() ** 2 + A**2 / 2), rel=1e-9
    )


def test_between_stride_rmse_zero_when_each_stride_has_the_desired_mean():
    rng = np.random.default_rng(0)
    desired = np.tile(_profile(44.6), (8, 1))
    err = rng.normal(size=desired.shape)
    err -= err.mean(axis=1, keepdims=True)  # zero-mean error in every stride
    assert between_stride_rmse(desired + err, desired) == pytest.approx(0.0, abs=1e-12)
    assert within_stride_rmse(desired + err, desired) == pytest.approx(
        np.mean(np.sqrt(np.mean(err**2, axis=1))), rel=1e-12
    )


def _butterworth_energy_gain(f_hz, cutoff_hz, order=4):
    """Energy gain of a zero-lag (forward-backward) Butterworth high-pass at f: |H|^4 with
    |H(f)|^2 = 1 / (1 + (fc / f)^(2 order))."""
    return (1.0 / (1.0 + (cutoff_hz / f_hz) ** (2 * order))) ** 2


@pytest.mark.parametrize("f_hz", [12.0, 15.0, 18.0, 30.0])
def test_oscillation_level_of_a_sine_follows_the_10_hz_butterworth(f_hz):
    # a sine of amplitude A has energy A^2 T / 2 per stride of T s, times the filter's gain
    fs, T, amp = 1000.0, 1.1, 2.0
    t = np.arange(0, 20 * T, 1 / fs)
    hs = np.arange(0, t[-1], T)
    e = amp * np.sin(2 * np.pi * f_hz * t) + 1.0 + 0.5 * np.sin(2 * np.pi * 3 * t)
    truth = amp**2 * T / 2 * _butterworth_energy_gain(f_hz, 10.0)
    assert oscillation_level(t, e, hs) == pytest.approx(truth, rel=0.02)
    # a 20 Hz cutoff would give a clearly different level in the 12-18 Hz band
    if f_hz < 20:
        assert _butterworth_energy_gain(f_hz, 20.0) < 0.5 * _butterworth_energy_gain(f_hz, 10.0)


def test_oscillation_level_ignores_slow_errors():
    fs, T, amp = 1000.0, 1.1, 2.0
    t = np.arange(0, 20 * T, 1 / fs)
    hs = np.arange(0, t[-1], T)
    slow = amp * np.sin(2 * np.pi * 3 * t) + 0.5 * np.sin(2 * np.pi * 4.5 * t) + 1.0
    assert oscillation_level(t, slow, hs) < 1e-3 * amp**2 * T / 2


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


def test_log_heel_strikes_use_the_20_n_contact_threshold():
    # each contact: 0 -> 30 N in 10 ms (crossing 20 N exactly at the true heel strike), a
    # 30 N toe-touch for 100 ms, then full stance; perfect tracking of the 44.6 % profile.
    # At 20 N the delivered end timing reads 44.6 %; a 40 N threshold would find the heel
    # strikes ~110 ms (10 % of the stride) late and read ~34.6 %.
    from hipexo.analysis.tracking import log_tracking_metrics

    t = np.arange(0, 12.0, 1e-3)
    hs = np.arange(0.05, 12.0, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    since = t - hs[np.clip(np.searchsorted(hs, t, side="right") - 1, 0, None)]
    ramp0 = 2.0 / 3.0 * 0.010  # ramp start before the heel strike: 20 / 30 of 10 ms
    grf = np.clip((since + ramp0) / 0.010, 0.0, 1.0) * 30.0
    grf = np.where(since >= 0.100, 30.0 + np.clip((since - 0.100) / 0.020, 0, 1) * 770.0, grf)
    nxt = hs[np.clip(np.searchsorted(hs, t, side="right"), None, hs.size - 1)]
    grf = np.where(nxt - t < ramp0, np.clip((t - nxt + ramp0) / 0.010, 0, 1) * 30.0, grf)
    grf = np.where((pct >= 60.0) & (nxt - t >= ramp0), 0.0, grf)
    grf[t < hs[0] - ramp0] = 0.0
    desired = np.array([profile_torque(s, 90.0, 17.0, 44.6, 7.0) for s in pct])
    signals = {"t_s": t, "desired_torque_nm_r": desired, "actual_torque_nm_r": desired.copy(),
               "grf_vertical_n_r": grf}
    m = log_tracking_metrics(signals, 70.0, legs="r")["r"]
    assert m["strides"] == hs.size - 1
    assert m["actual_end_timing_pct"] == pytest.approx(44.6, abs=0.2)


def test_strides_from_the_first_to_the_last_sample_all_count():
    # heel strikes at 0, 1, 2, 3 s and a record from exactly 0 to 3 s: three complete strides,
    # each with a 30 Hz error of amplitude 1 (energy 1^2 x 1 s / 2 x the filter's gain)
    t = np.arange(3001) / 1000.0
    hs = np.array([0.0, 1.0, 2.0, 3.0])
    e = np.sin(2 * np.pi * 30.0 * t)
    levels = oscillation_levels(t, e, hs)
    assert levels == pytest.approx(np.full(3, 0.5 * _butterworth_energy_gain(30.0, 10.0)), rel=0.02)
    assert complete_strides(t, np.ones(t.size, bool), hs).tolist() == [True] * 3
    m = tracking_metrics(t, e, np.zeros(t.size), hs, 70.0)
    assert m["strides"] == 3 and m["oscillation_level"] == pytest.approx(levels.mean())


def test_no_strides_is_a_clear_error():
    for f in (within_stride_rmse, between_stride_rmse, profile_rmse):
        with pytest.raises(InputError, match="no strides"):
            f(np.zeros((0, 101)), np.zeros((0, 101)))


@pytest.mark.parametrize("peak_nm", [0.5, 7.0])
def test_errors_in_pct_of_a_peak_below_and_above_1_nm(peak_nm):
    # a constant error of 10 % of the peak is 10 % whatever the peak's size
    t = np.arange(0, 6.0, 1e-3)
    hs = np.arange(0.05, 6.0, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    desired = np.array([profile_torque(s, 90.0, 17.0, 44.6, peak_nm) for s in pct])
    m = tracking_metrics(t, desired + 0.1 * peak_nm, desired, hs, 70.0)
    assert m["within_stride_rmse_pct"] == pytest.approx(10.0, rel=1e-3)
    assert m["between_stride_rmse_pct"] == pytest.approx(10.0, rel=1e-3)


def test_errors_in_pct_of_a_zero_profile_are_undefined():
    t = np.arange(0, 6.0, 1e-3)
    hs = np.arange(0.05, 6.0, 1.1)
    m = tracking_metrics(t, np.full(t.size, 0.3), np.zeros(t.size), hs, 70.0)
    assert m["within_stride_rmse_nm"] == pytest.approx(0.3) and np.isnan(m["within_stride_rmse_pct"])


def test_strides_that_start_before_or_end_after_the_record_are_left_out():
    # heel strikes at -0.5, 0.5, 1.5, 2.5, 3.5 s and a record of 0-3 s: strides 0.5-1.5 and
    # 1.5-2.5 s lie inside, the first starts before it and the last ends after it
    t = np.arange(3001) / 1000.0
    hs = np.array([-0.5, 0.5, 1.5, 2.5, 3.5])
    ok = np.ones(t.size, bool)
    ok[(t > 1.0) & (t < 1.1)] = False  # the first inside stride is not all ok
    assert complete_strides(t, ok, hs).tolist() == [False, True]
    assert oscillation_levels(t, np.sin(2 * np.pi * 30.0 * t), hs).size == 2


def _walk(peak_nm=7.0, end=44.6, duration_s=12.0):
    t = np.arange(0, duration_s, 1e-3)
    hs = np.arange(0.05, duration_s, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    return t, hs, np.array([profile_torque(s, 90.0, 17.0, end, peak_nm) for s in pct])


def test_perfect_tracking_delivers_the_programmed_timing_by_both_rules():
    # fall-fit: the programmed end 44.6 %; 5 % rule: peak + F acos(-0.9) / pi (F = 27.6 %)
    t, hs, desired = _walk()
    m = tracking_metrics(t, desired, desired, hs, 70.0)
    assert m["actual_end_timing_pct"] == pytest.approx(44.6, abs=0.2)
    rule = 17.0 + 27.6 * np.arccos(-0.9) / np.pi
    assert m["actual_end_timing_threshold_pct"] == pytest.approx(rule, abs=0.2)
    assert m["actual_peak_magnitude_nm_per_kg"] == pytest.approx(7.0 / 70.0, rel=1e-3)
    assert m["peak_actual_torque_nm"] == m["peak_desired_torque_nm"] == pytest.approx(7.0, rel=1e-3)


def test_oscillation_rms_pct_of_a_15_hz_error_with_the_default_filter():
    # error A sin(2 pi 15 t), A = 10 % of the 7 Nm peak, 33 half periods per 1.1 s stride (so
    # each stride holds exactly A^2 T / 2): high-passed RMS = A / sqrt(2) x the amplitude gain
    # of the default filter (10 Hz, 4th order, zero lag: 0.926 in energy at 15 Hz; 9 or 11 Hz,
    # 3rd or 5th order give 0.967, 0.851, 0.845, 0.966)
    t, hs, desired = _walk()
    amp = 0.7
    m = tracking_metrics(t, desired + amp * np.sin(2 * np.pi * 15.0 * t), desired, hs, 70.0)
    energy_gain = _butterworth_energy_gain(15.0, 10.0)
    assert m["oscillation_rms_pct"] == pytest.approx(100 * amp / np.sqrt(2) * np.sqrt(energy_gain) / 7.0, rel=0.005)
    assert m["oscillation_level"] == pytest.approx(amp**2 / 2 * energy_gain * 1.1, rel=0.01)


def test_a_cutoff_above_nyquist_names_both_frequencies():
    t = np.arange(1000) / 1000.0  # 1 kHz: Nyquist 500 Hz
    with pytest.raises(InputError, match="cutoff 600.0 Hz must be below the Nyquist frequency 500 Hz"):
        oscillation_level(t, np.zeros(t.size), np.array([0.0, 0.5]), cutoff_hz=600.0)


def test_highpass_default_is_10_hz_and_cutoffs_up_to_nyquist():
    # at its cutoff a zero-lag Butterworth passes half the amplitude (|H|^2 = 1/2, applied twice)
    from hipexo.analysis.tracking import highpass

    t = np.arange(4000) / 1000.0
    y = highpass(t, np.sin(2 * np.pi * 10.0 * t))
    assert np.max(np.abs(y[1000:3000])) == pytest.approx(0.5, rel=0.01)
    # 4th order: at 5 Hz the amplitude gain is 1 / (1 + 2^8) (3rd: 1 / 65, 5th: 1 / 1025)
    y5 = highpass(t, np.sin(2 * np.pi * 5.0 * t))
    assert np.max(np.abs(y5[1000:3000])) == pytest.approx(1 / 257, rel=0.02)
    assert np.all(np.isfinite(highpass(t, np.zeros(t.size), cutoff_hz=499.0)))
    with pytest.raises(InputError, match="Nyquist"):
        highpass(t, np.zeros(t.size), cutoff_hz=501.0)
    half = np.arange(100) * 0.5  # 2 Hz exactly: a cutoff at the 1 Hz Nyquist frequency fails
    with pytest.raises(InputError, match="Nyquist frequency 1 Hz"):
        highpass(half, np.zeros(half.size), cutoff_hz=1.0)
    # the check uses the rate the filter is designed for (rounded to 1e-6 Hz): a cutoff just
    # below half the measured 1000.0000002 Hz lies at or above half the design's 1000 Hz
    fast = np.arange(1000) / 1000.0000002
    with pytest.raises(InputError, match="Nyquist frequency 500 Hz"):
        highpass(fast, np.zeros(fast.size), cutoff_hz=500.00000005)


def test_highpass_counts_missing_samples_as_zero_error():
    from hipexo.analysis.tracking import highpass

    t = np.arange(2000) / 1000.0
    x = np.zeros(t.size)
    x[500:700] = np.nan
    x[900] = np.inf
    assert np.all(highpass(t, x) == 0.0)


def test_oscillation_level_without_a_stride_inside_the_record_is_a_clear_error():
    t = np.arange(1000) / 1000.0
    with pytest.raises(InputError, match="no complete stride"):
        oscillation_level(t, np.zeros(t.size), np.array([0.5, 1.5]))


def test_oscillation_level_of_a_single_stride():
    t = np.arange(2001) / 1000.0
    e = np.sin(2 * np.pi * 30.0 * t)
    assert oscillation_level(t, e, np.array([0.5, 1.5])) == pytest.approx(
        0.5 * _butterworth_energy_gain(30.0, 10.0), rel=0.02)  # fmt: skip


def test_end_timing_of_a_fall_that_wraps_past_100_pct():
    # onset 50, peak 80, end 10 %: the fall crosses the stride's end; timings are counted from
    # the peak's stride, so the end reads 110 % and the 5 % rule 80 + 30 acos(-0.9) / pi
    curve = np.array([profile_torque(s, 50.0, 80.0, 10.0, 7.0) for s in np.linspace(0, 100, 1001)])
    assert end_timing_fall_fit(curve) == pytest.approx(110.0, abs=0.05)
    assert end_timing_threshold(curve) == pytest.approx(80.0 + 30.0 * np.arccos(-0.9) / np.pi, abs=0.05)


def test_no_end_timing_without_a_positive_peak_and_each_level_on_its_own():
    from hipexo.analysis.tracking import _crossings_after_peak

    for level_nm in (0.0, -0.5, -2.0):
        assert np.isnan(end_timing_threshold(np.full(101, level_nm)))
    pct = np.linspace(0, 100, 101)
    assert np.isnan(end_timing_threshold(np.interp(pct, [0, 50, 60], [0.0, 0.0, -1.0])))
    # a small positive peak (0.5 Nm) has a timing: 0.025 Nm is crossed at 50 + 10 x 0.95 %
    small = np.interp(pct, [0, 50, 60, 100], [0.5, 0.5, 0.0, 0.0])
    assert end_timing_threshold(small) == pytest.approx(59.5, abs=1e-9)
    # a curve that falls to 30 % of its peak only: no 5 % crossing, but a 50 % one (at 75 %)
    curve = np.interp(np.linspace(0, 100, 101), [0, 50, 100], [10.0, 10.0, 3.0])
    peak_pct, cross = _crossings_after_peak(curve, np.array([0.05, 0.5]))
    assert np.isnan(cross[0]) and cross[1] == pytest.approx(50 + 50 * 5 / 7, abs=1e-9)


def test_log_heel_strikes_from_a_100_hz_grf_are_interpolated_between_samples():
    # second method: the metrics from the log's GRF equal those from the true heel strikes,
    # which lie halfway between the 10 ms samples (GRF linear through 20 N around each)
    from hipexo.analysis.tracking import log_tracking_metrics

    t = np.arange(0, 12.0, 0.01)
    hs = np.arange(0.055, 12.0, 1.1)
    pct = np.interp(t, hs, np.arange(hs.size) * 100.0) % 100.0
    d = t - hs[np.argmin(np.abs(t[:, None] - hs[None, :]), axis=1)]  # to the nearest one
    grf = np.where((d >= -0.01) & (d <= 0.66), np.clip(20.0 + 2000.0 * d, 0.0, 800.0), 0.0)
    desired = np.array([profile_torque(s, 90.0, 17.0, 44.6, 7.0) for s in pct])
    actual = np.array([profile_torque(s, 90.0, 17.0, 47.0, 7.5) for s in pct])
    sig = {"t_s": t, "desired_torque_nm_r": desired, "actual_torque_nm_r": actual,
           "grf_vertical_n_r": grf}
    from_grf = log_tracking_metrics(sig, 70.0, legs="r")["r"]
    truth = log_tracking_metrics(sig, 70.0, heel_strikes_s={"r": hs}, legs="r")["r"]
    assert from_grf["strides"] == truth["strides"] == hs.size - 1
    for k in ("within_stride_rmse_nm", "profile_rmse_nm", "actual_end_timing_pct"):
        assert from_grf[k] == pytest.approx(truth[k], rel=1e-6)


def test_threshold_crossing_by_hand_on_a_kinked_and_a_plateaued_curve():
    pct = np.linspace(0, 100, 101)
    # 10 Nm to 50 %, straight down to 0.2 Nm at 60 %, flat after: 0.5 Nm (5 %) is crossed at
    # 50 + 10 x 9.5 / 9.8 %, between the samples at 59 and 60 %
    kinked = np.interp(pct, [0, 50, 60, 100], [10.0, 10.0, 0.2, 0.2])
    assert end_timing_threshold(kinked) == pytest.approx(50 + 10 * 9.5 / 9.8, abs=1e-9)
    # down to exactly 0.5 Nm at 60 %, flat to 70 %, then to 0: first *below* 5 % just after 70 %
    plateau = np.interp(pct, [0, 50, 60, 70, 80, 100], [10.0, 10.0, 0.5, 0.5, 0.0, 0.0])
    assert end_timing_threshold(plateau) == pytest.approx(70.0, abs=1e-9)


def test_metrics_keep_only_the_strides_inside_the_record():
    # heel strikes 1 s apart from -0.5 to 3.5 s, record 0-3 s: the two strides inside count,
    # each 1 s long; a 30 Hz error of 10 % of a constant 7 Nm desired torque
    t = np.arange(3001) / 1000.0
    hs = np.array([-0.5, 0.5, 1.5, 2.5, 3.5])
    desired = np.full(t.size, 7.0)
    m = tracking_metrics(t, desired + 0.7 * np.sin(2 * np.pi * 30.0 * t), desired, hs, 70.0)
    gain = np.sqrt(_butterworth_energy_gain(30.0, 10.0))
    assert m["strides"] == 2
    assert m["oscillation_rms_pct"] == pytest.approx(10.0 / np.sqrt(2) * gain, rel=0.02)


def test_rows_high_passed_together_equal_each_alone_and_feed_the_same_metrics():
    from hipexo.analysis.tracking import highpass

    t = np.arange(0, 12.0, 1e-3)
    hs = np.arange(0.05, 12.0, 1.1)
    rng = np.random.default_rng(3)
    desired = 5.0 * np.sin(2 * np.pi * t / 1.1) ** 2
    actual = desired + 0.3 * np.sin(2 * np.pi * 25.0 * t) + 0.1 * rng.standard_normal(t.size)
    other = actual[::-1].copy()
    rows = highpass(t, np.stack([actual - desired, other - desired]))
    assert rows.shape == (2, t.size)
    assert np.array_equal(rows[0], highpass(t, actual - desired))
    assert np.array_equal(rows[1], highpass(t, other - desired))
    # the 25 Hz error is above the cutoff: it must be there, not filtered away
    assert oscillation_level(t, actual - desired, hs) > 1e-3
    ok = complete_strides(t, t > 2.0, hs)
    given = tracking_metrics(t, actual, desired, hs, 70.0, ok, highpassed_error_nm=rows[0])
    assert given == tracking_metrics(t, actual, desired, hs, 70.0, ok)
    levels = oscillation_levels(t, rows[0], hs, highpassed=True)
    assert np.array_equal(levels, oscillation_levels(t, actual - desired, hs))


def test_complete_strides_by_hand():
    t = np.arange(0, 5.0, 0.5)  # samples 0, 0.5, ..., 4.5 s
    hs = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    ok = np.ones(t.size, bool)
    ok[3] = False  # 1.5 s: inside stride 1-2 only
    ok[8] = False  # 4.0 s: the end sample of stride 3-4 (its ends count)
    assert complete_strides(t, ok, hs).tolist() == [True, False, True, False]
    ok[:] = True
    ok[2] = False  # 1.0 s: end of stride 0-1 and start of 1-2
    assert complete_strides(t, ok, hs).tolist() == [False, False, True, True]


def test_oscillation_energy_of_a_stride_from_the_first_sample_is_the_trapezoid_integral():
    from hipexo.analysis.tracking import highpass

    # a stride that starts at the record's first sample: its energy includes the first
    # interval, which a wrong start of the running integral would change
    t = np.arange(3300) * 1e-3
    hs = np.array([0.0, 1.1, 2.2])
    e = np.cos(2 * np.pi * 20.0 * t) * (1.0 + t)
    hp = highpass(t, e)
    levels = oscillation_levels(t, e, hs)
    for k, (a, b) in enumerate(((0, 1100), (1100, 2200))):  # bounds on samples
        ref = np.trapezoid(hp[a:b + 1] ** 2, t[a:b + 1])
        assert levels[k] == pytest.approx(ref, rel=1e-12)
    assert levels[0] > 0.4  # the 20 Hz error passes the 10 Hz high-pass


@pytest.mark.parametrize("n_t, n_e", [(1000, 999), (1, 1), (0, 0)])
def test_an_error_that_does_not_match_its_time_is_a_one_line_error(n_t, n_e):
    t = np.arange(n_t) * 1e-3
    for highpassed in (False, True):
        with pytest.raises(InputError, match="same 1-D series of at least two samples"):
            oscillation_levels(t, np.zeros(n_e), [0.1, 0.5], highpassed=highpassed)


def test_a_two_sample_high_passed_error_is_one_trapezoid():
    # the shortest series the energy integral takes: 0.5 (1^2 + 2^2) x 1 ms, by hand
    levels = oscillation_levels(np.array([0.0, 1e-3]), np.array([1.0, 2.0]), [0.0, 1e-3],
                                highpassed=True)
    assert levels.tolist() == pytest.approx([2.5e-3], rel=1e-12)
