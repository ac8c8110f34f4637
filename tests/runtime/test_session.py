"""The control session's tick and log rows, ticked by hand (no loop, no process)."""

import numpy as np

from hipexo.runtime.logfile import signal_names
from hipexo.runtime.session import ControlSession, SessionSpec, shared_block
from hipexo.runtime.shared import LOG_SIGNALS


def test_run_log_columns_cover_the_standard_signals():
    assert set(signal_names()) <= set(LOG_SIGNALS)
    assert len(set(LOG_SIGNALS)) == len(LOG_SIGNALS)


def test_log_row_holds_what_the_controller_reports_by_name():
    spec = SessionSpec(duration_s=5.0, rt_priority=None, seed=2)
    block = shared_block(spec)
    session = ControlSession(spec, block)
    try:
        for k in range(1500):  # long enough for heel strikes and non-trivial outputs
            session.tick(k, k * 1e-3 + 1e-5)
            if k % 1000 == 0:
                block.ring.pop_all()
        rows = block.ring.pop_all()
    finally:
        session.device.close()
    last = dict(zip(LOG_SIGNALS, rows[-1], strict=True))
    snap = session.controller.snapshot()  # the controller's own names for its last tick
    for name, value in snap.items():
        if name == "t_s":
            assert last["device_t_s"] == value  # the controller's clock: the twin's
        else:
            assert last[name] == value, name
    assert last["t_s"] == 1499e-3 + 1e-5  # the loop's time
    np.testing.assert_array_equal(rows[:, LOG_SIGNALS.index("sample_id")],
                                  np.arange(1500 - len(rows), 1500) + 1)  # fmt: skip
