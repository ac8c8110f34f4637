"""1 kHz pacing: hipexo's RealtimeLoop next to opensourceleg's SoftRealtimeLoop, same run.

Each loop runs the same body (~20 us of Python work) for `LOOP_S` seconds in the main thread of
this process, one after the other, with the same scheduling (first SCHED_OTHER, then, when the
OS allows, SCHED_FIFO for every loop alike). Periods are measured the same way for all loops:
the monotonic time at which the body starts. SoftRealtimeLoop runs in both of its modes:
relative sleeps (default) and `maintain_original_phase=True` (absolute deadlines).

Then the product: `hipexo run --device sim` (control process, SCHED_FIFO when allowed, HDF5
logging and a status reader in the supervising process) for `RUN_S` seconds, held to the goals
of the issue: mean rate within 0.1 % of 1000 Hz and p99 |period - 1 ms| <= 0.1 ms.
Set HIPEXO_BENCH_LOOP_S / HIPEXO_BENCH_RUN_S to change the durations (defaults 5 s / 20 s).
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.harness import Result

LOOP_S = float(os.environ.get("HIPEXO_BENCH_LOOP_S", "5"))
RUN_S = float(os.environ.get("HIPEXO_BENCH_RUN_S", "20"))
T_NS = 1_000_000


def _body(starts: list):
    mono = time.monotonic_ns

    def body(*_):
        starts.append(mono())
        x = 0
        for i in range(150):  # ~20 us of interpreter work, like a tick
            x += i

    return body


def _stats(starts: list) -> dict:
    s = np.asarray(starts, dtype=np.int64)
    periods = np.diff(s)
    n = len(s)
    return {
        "rate_err_pct": abs((n - 1) / ((s[-1] - s[0]) / 1e9) / 1000.0 - 1.0) * 100,
        "p99_us": float(np.percentile(np.abs(periods - T_NS), 99)) / 1e3,
        "max_ms": float(periods.max()) / 1e6,
        # how far the last tick is off the grid of the first one, ms
        "drift_ms": abs(float(s[-1] - s[0] - (n - 1) * T_NS)) / 1e6,
    }


def _hipexo_loop() -> dict:
    from hipexo.runtime.loop import RealtimeLoop

    starts: list = []
    RealtimeLoop(_body(starts), duration_s=LOOP_S).run()
    return _stats(starts)


def _osl_loop(original_phase: bool) -> dict:
    from opensourceleg.utilities.softrealtimeloop import SoftRealtimeLoop

    starts: list = []
    body = _body(starts)
    loop = SoftRealtimeLoop(dt=0.001, report=False, maintain_original_phase=original_phase)
    t_end = time.monotonic() + LOOP_S
    for _ in loop:
        body()
        if time.monotonic() >= t_end:
            loop.stop()
    return _stats(starts)


def _set_fifo(on: bool) -> bool:
    try:
        if on:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(50))
        else:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        return True
    except (AttributeError, OSError):
        return False


def _compare(label: str) -> list[Result]:
    out = []
    mine = _hipexo_loop()
    refs = {}
    try:
        refs["SoftRealtimeLoop"] = _osl_loop(False)
        refs["SoftRealtimeLoop(original phase)"] = _osl_loop(True)
    except Exception as exc:  # noqa: BLE001 - any failure of the reference: say so, go on
        out.append(Result(f"loop [{label}] opensourceleg", float("nan"), "",
                          goal=f"reference unavailable: {exc} (pip install --no-deps opensourceleg)"))  # fmt: skip
    for key, unit, goal in (
        ("p99_us", "us", "p99 |T - 1 ms|"),
        ("max_ms", "ms", "longest period"),
        ("rate_err_pct", "%", "|mean rate / 1 kHz - 1|"),
        ("drift_ms", "ms", f"|drift| after {LOOP_S:g} s"),
    ):
        if not refs:
            out.append(Result(f"loop [{label}] {goal}", mine[key], unit))
        for name, ref in refs.items():
            out.append(Result(f"loop [{label}] {goal}", mine[key], unit, reference=ref[key],
                              reference_name=name, goal=f"= {ref[key]:.4g} {unit}"))  # fmt: skip
    return out


def _run_session() -> list[Result]:
    from hipexo.runtime.session import SessionSpec
    from hipexo.runtime.supervisor import supervise

    with tempfile.TemporaryDirectory() as tmp:
        r = supervise(SessionSpec(duration_s=RUN_S), Path(tmp) / "run.h5",
                      on_status=lambda s: None)  # fmt: skip
    t = r.timing
    rate_err = abs(t.mean_rate_hz / 1000.0 - 1.0) * 100
    fifo = "SCHED_FIFO" if "realtime" in r.os and "not" not in r.os["realtime"] else "SCHED_OTHER"
    tag = f"run --device sim {RUN_S:g} s, {fifo}"
    return [
        Result(f"{tag}: |mean rate / 1 kHz - 1|", rate_err, "%", goal="<= 0.1 %",
               passed=rate_err <= 0.1),
        Result(f"{tag}: p99 |T - 1 ms|", t.period_p99_error_ms * 1e3, "us", goal="<= 100 us",
               passed=t.period_p99_error_ms <= 0.1),
        Result(f"{tag}: longest period", t.period_max_ms, "ms"),
        Result(f"{tag}: overruns / skipped", t.overruns, "ticks", goal=f"skipped {t.skipped}"),
        Result(f"{tag}: drift", t.drift_ms, "ms", goal="bounded (absolute deadlines)"),
    ]  # fmt: skip


def run() -> list[Result]:
    results = _compare("SCHED_OTHER")
    if _set_fifo(True):
        try:
            results += _compare("SCHED_FIFO")
        finally:
            _set_fifo(False)
    return results + _run_session()


if __name__ == "__main__":
    for r in run():
        print(r)
