"""`hipexo view LOG.h5`: the replay source against the log it plays, and the page in Chromium."""

import io
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from hipexo.console.source import CHANNELS, PLOTTED, ReplaySource
from hipexo.io.logfile import write_log
from hipexo.runtime import shared as M
from hipexo.runtime.session import ControlSession, SessionSpec, shared_block


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    """A 6 s run log made by a control session ticked by hand (no loop, no process)."""
    spec = SessionSpec(duration_s=None, rt_priority=None, seed=7, ring_capacity=8192)
    block = shared_block(spec)
    session = ControlSession(spec, block)
    for k in range(6000):
        session.tick(k, k * 1e-3)
    session.device.close()
    rows = block.ring.pop_all()
    signals = {name: rows[:, j] for j, name in enumerate(M.LOG_SIGNALS)}
    path = tmp_path_factory.mktemp("view") / "run.h5"
    return write_log(path, signals, simulated=True, attrs={"stop_reason": "duration"}), signals


def test_replay_hands_out_every_tenth_row_of_the_log_in_time(log):
    path, sig = log
    src = ReplaySource(path, speed=4.0)
    src.seek(0.0, paused=True)
    cursor, batch = src.read(0)
    assert cursor == 1 and len(batch["t"]) == 1  # paused at the start: only row 0
    src.seek(2.0)
    cursor, batch = src.read(0)
    n = cursor
    assert sig["t_s"][n - 1] <= 2.0 < sig["t_s"][n]
    for name in CHANNELS:
        np.testing.assert_array_equal(batch["cols"][name], sig[name][:n:10])
    t0 = time.monotonic()
    src.seek(paused=False)
    time.sleep(0.25)
    cursor2, batch2 = src.read(cursor)
    wall = time.monotonic() - t0  # what the sleep really took (more on a busy machine)
    played = sig["t_s"][cursor2 - 1] - sig["t_s"][cursor - 1]
    assert 4.0 * 0.25 - 0.05 <= played <= 4.0 * wall + 0.05  # speed x wall time
    assert batch2["t"][0] >= sig["t_s"][cursor]
    st = src.status()
    assert st["mode"] == "replay" and st["simulated"] and st["stop_reason"] == "duration"
    assert set(PLOTTED.values()) <= set(CHANNELS)


def test_view_rejects_bad_input_with_one_line(tmp_path, capsys):
    from hipexo.cli import main

    assert main(["view", str(tmp_path / "missing.h5")]) == 2
    (tmp_path / "bad.h5").write_bytes(b"not hdf5")
    assert main(["view", str(tmp_path / "bad.h5")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(line.startswith("hipexo: error:") for line in err)


def test_view_page_replays_scrubs_and_has_no_controls(log, browser):
    path, sig = log
    proc = subprocess.Popen([sys.executable, "-m", "hipexo", "view", str(path), "--speed", "1",
                             "--duration", "60"], stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        url = re.search(r"view: (\S+)", proc.stderr.readline()).group(1)
        page = browser.new_page()
        page.goto(url)
        page.wait_for_function("hipexoStats.paints > 5", timeout=20_000)
        assert not page.locator("#stop").is_visible() and page.locator("#scrub").is_visible()
        from PIL import Image

        a = np.asarray(Image.open(io.BytesIO(page.locator("#p_tr").screenshot())))
        time.sleep(0.6)
        b = np.asarray(Image.open(io.BytesIO(page.locator("#p_tr").screenshot())))
        assert np.mean(np.any(a != b, axis=2)) > 0.01
        token = url.split("token=")[1]
        r = page.request.post(url.split("?")[0] + "api/stop",
                              headers={"Authorization": f"Bearer {token}"})
        assert r.status == 409  # a replay has no controls
        r = page.request.post(url.split("?")[0] + "api/replay", data={"t_s": 1.0, "paused": True},
                              headers={"Authorization": f"Bearer {token}"})
        assert r.ok and r.json()["paused"] and r.json()["position_s"] == pytest.approx(1.0)
        page.wait_for_function("hipexoStats.last_t !== null && hipexoStats.last_t <= 1.0",
                               timeout=5_000)
    finally:
        proc.terminate()
        proc.wait(10)
