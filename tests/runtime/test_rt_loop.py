import threading
import time

import numpy as np
import pytest

from hipexo.runtime.loop import RealtimeLoop, TickRecord, apply_os_tuning

T = 0.001
T_NS = 1_000_000


def test_loop_keeps_rate_and_never_runs_early():
    seen = []
    # real-time priority when the OS allows, as `hipexo run` asks for it
    loop = RealtimeLoop(lambda k, t_s: seen.append((k, t_s)), duration_s=2.0, rt_priority=10)
    s = loop.start().join(timeout=30)
    assert s.ticks == 2000 and [k for k, _ in seen] == list(range(2000))
    # loose on a loaded CI machine: the strict figures are in benchmarks/bench_loop.py
    assert s.mean_rate_hz == pytest.approx(1000.0, rel=0.01)
    start, late, _ = loop.record.arrays()
    t0 = loop.record.header[3]
    assert np.all(late >= 0)  # a tick never starts before its deadline
    # deadlines stay on the absolute grid t0 + j T, whatever the lateness: no drift
    assert np.all((start - late - t0) % T_NS == 0)
    # t_s handed to the tick is its start time since the first deadline
    np.testing.assert_allclose([t for _, t in seen], (start - t0) * 1e-9, atol=1e-12)


def _stall_at_100(k, t_s):
    if k == 100:
        time.sleep(0.0035)


def test_a_short_stall_is_caught_up_without_losing_ticks():
    loop = RealtimeLoop(_stall_at_100, max_ticks=300, spin_s=0.0002)
    s = loop.run()
    start, late, _ = loop.record.arrays()
    t0 = loop.record.header[3]
    # a 3.5 ms tick at deadline D ends after D + 3 T: the deadlines D + T .. D + 3 T run at
    # once, back to back; the loop is on the grid again by D + 4 T
    assert s.overruns >= 1
    assert start[103] - start[100] >= 3_500_000 and late[101] >= 2_500_000
    # ticks 100-104 ran for consecutive deadlines: nothing lost in the stall
    deadlines = start - late - t0
    np.testing.assert_array_equal(deadlines[100:105] - deadlines[100], np.arange(5) * T_NS)
    assert np.all(deadlines % T_NS == 0)


def test_a_long_stall_skips_the_missed_deadlines():
    loop = RealtimeLoop(_stall_at_100, max_ticks=300, spin_s=0.0002, max_catch_up=1)
    s = loop.run()
    start, late, comp = loop.record.arrays()
    # D + T and D + 2 T are skipped, D + 3 T runs at once (late): no burst of catch-up ticks
    assert s.overruns >= 1 and s.skipped >= 2
    assert start[101] - start[100] >= 3_500_000
    # tick 101 is due at the last deadline already passed when tick 100 ended (exact, however
    # long the OS then keeps the thread from running it; `late[101] < T` was not, under load)
    end_100, due_101 = start[100] + comp[100], start[101] - late[101]
    assert end_100 - T_NS < due_101 <= end_100 and due_101 - (start[100] - late[100]) >= 3 * T_NS
    assert np.all((start - late - loop.record.header[3]) % T_NS == 0)
    assert s.ticks == 300


def test_stop_from_another_thread_and_after_delay():
    loop = RealtimeLoop(lambda k, t_s: None).start()
    time.sleep(0.2)
    n = loop.ticks
    loop.stop(after_s=0.1)
    s = loop.join(timeout=10)
    assert n + 90 <= s.ticks <= n + 400  # 100 more ticks requested, some already ran


def test_tick_exception_stops_the_loop_and_is_raised():
    def tick(k, t_s):
        if k == 5:
            raise RuntimeError("boom")

    loop = RealtimeLoop(tick, max_ticks=100).start()
    with pytest.raises(RuntimeError, match="boom"):
        loop.join(timeout=10)
    assert loop.ticks == 5


def test_record_in_a_shared_buffer_is_readable_from_outside():
    buf = bytearray(TickRecord.nbytes(500))
    loop = RealtimeLoop(lambda k, t_s: None, max_ticks=400, record=TickRecord(500, T, buf))
    loop.run()
    other = TickRecord(500, T, buf)  # a second view, as another process would attach
    assert other.ticks == 400
    assert other.summary().mean_rate_hz == loop.summary().mean_rate_hz
    assert other.summary(last=100).ticks == 100


def test_record_wraps_and_keeps_the_latest_ticks():
    rec = TickRecord(50, T)
    loop = RealtimeLoop(lambda k, t_s: None, max_ticks=120, record=rec)
    loop.run()
    start, _, _ = rec.arrays()
    assert rec.ticks == 120 and len(start) == 50 and np.all(np.diff(start) > 0)


def test_os_tuning_is_best_effort():
    result = {}

    def body():
        result.update(apply_os_tuning(cpu=0, rt_priority=1))

    th = threading.Thread(target=body)  # a throw-away thread: the priority dies with it
    th.start()
    th.join()
    assert result["affinity"] == [0] or str(result["affinity"]).startswith("not applied")
    assert result["realtime"] == "SCHED_FIFO 1" or result["realtime"].startswith("not applied")
