import numpy as np
import pytest

from hipexo.runtime.timing import period_error_ms, summarise

T_NS = 1_000_000


def test_perfect_grid_has_no_error_and_exact_rate():
    start = np.arange(1001, dtype=np.int64) * T_NS + 123
    s = summarise(start, np.zeros(1001), np.full(1001, 50_000), period_s=0.001)
    assert s.mean_rate_hz == pytest.approx(1000.0, rel=1e-12)
    assert s.period_p99_error_ms == 0.0 and s.period_max_ms == pytest.approx(1.0)
    assert s.overruns == 0 and s.drift_ms == 0.0
    assert s.compute_mean_us == pytest.approx(50.0)


def test_late_ticks_percentile_and_max_by_hand():
    # 1001 ticks on the grid; 10 of them start 0.4 ms late. Each late tick makes one period
    # 1.4 ms and the next 0.6 ms: 20 of 1000 periods (2 %) have |error| = 0.4 ms, so the 99th
    # percentile is 0.4 ms, the longest period 1.4 ms, and the mean rate unchanged (the last
    # tick is on time).
    late = np.zeros(1001)
    late[100:1000:100] = 400_000
    late[55] = 400_000
    start = (np.arange(1001) * T_NS + late).astype(np.int64)
    s = summarise(start, late, np.full(1001, 10_000), period_s=0.001)
    assert s.period_p99_error_ms == pytest.approx(0.4)
    assert s.period_max_ms == pytest.approx(1.4)
    assert s.period_min_ms == pytest.approx(0.6)
    assert s.mean_rate_hz == pytest.approx(1000.0)
    assert s.lateness_max_ms == pytest.approx(0.4)
    assert np.count_nonzero(period_error_ms(start, 0.001) > 0.3) == 20


def test_overruns_are_ticks_ending_after_the_next_deadline():
    n = 10
    start = np.arange(n, dtype=np.int64) * T_NS
    late = np.zeros(n)
    comp = np.full(n, 100_000.0)
    late[3], comp[3] = 300_000, 800_000  # ends 1.1 ms after its deadline: overrun
    late[5], comp[5] = 100_000, 850_000  # ends 0.95 ms after: not an overrun
    assert summarise(start, late, comp, period_s=0.001).overruns == 1


def test_relative_sleep_loop_drifts_absolute_does_not():
    # A loop that sleeps T after each tick's 10 us of work runs every 1.010 ms: after 10 s
    # it is 100 ms behind the clock; its mean rate is 1000 / 1.01 Hz.
    n = 10_001
    start = (np.arange(n) * (T_NS + 10_000)).astype(np.int64)
    s = summarise(start, np.zeros(n), np.full(n, 10_000), period_s=0.001)
    assert s.drift_ms == pytest.approx(100.0)
    assert s.mean_rate_hz == pytest.approx(1000.0 / 1.01)


def test_skipped_deadlines_count_against_rate_not_drift():
    # 3 deadlines skipped after a stall: ticks stay on the grid, 3 fewer of them.
    k = np.r_[np.arange(0, 50), np.arange(53, 100)]
    start = (k * T_NS).astype(np.int64)
    s = summarise(start, np.zeros(len(k)), np.zeros(len(k)), period_s=0.001, skipped=3)
    assert s.drift_ms == pytest.approx(0.0)
    assert s.period_max_ms == pytest.approx(4.0)
    assert s.mean_rate_hz == pytest.approx((len(k) - 1) / 0.099)


def test_empty_and_mismatched_inputs():
    s = summarise(np.zeros(0), np.zeros(0), np.zeros(0), period_s=0.001)
    assert s.ticks == 0 and s.mean_rate_hz == 0.0
    with pytest.raises(ValueError):
        summarise(np.zeros(3), np.zeros(2), np.zeros(3), period_s=0.001)
