"""Live optimisation through the real-time runtime (slow: minutes of real time; set
HIPEXO_SLOW=1). The profile changes at least three times, every change at a right heel strike
through the cross-fade (read back from the log), no fault, a clean end; also over the UDP
bridge against `hipexo emulate` as a second process."""

import json
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from hipexo.cli import main
from hipexo.io.logfile import read_log

pytestmark = pytest.mark.skipif(not os.environ.get("HIPEXO_SLOW"), reason="slow: set HIPEXO_SLOW=1")

ARGS = ["--budget-min", "2", "--bout-s", "20", "--baseline-s", "20", "--participant", "P01", "--json"]


def check(res, folder):
    assert res["faults"] == []
    changes = res["profile_changes"]
    assert len(changes) >= 3
    assert all(c["at_heel_strike"] and c["assisting"] for c in changes)
    for c in changes:
        # through the fade: at the change the torque is still the old profile's, one stride
        # later the new one's (a switch without the fade would jump by profile_jump_nm)
        assert c["fade_start_error_nm"] < 0.05
        assert c["fade_end_error_nm"] < 0.05
    assert max(c["profile_jump_nm"] for c in changes) > 0.5  # the test can tell
    signals, attrs = read_log(folder / "run.h5")
    assert attrs["complete"] and np.all(signals["fault_r"] == 0) and np.all(signals["fault_l"] == 0)
    assert res["stop_reason"] in ("interrupted", "duration")  # the optimiser's clean ramp-down
    assert res["simulated"] is True
    assert res["ending"] == "budget"


def test_live_on_the_twin(tmp_path, capsys):
    code = main(["optimize", "--device", "sim", *ARGS, "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, out.err
    check(json.loads(out.out), tmp_path)


def test_live_over_the_udp_bridge_against_hipexo_emulate(tmp_path, capsys):
    from hipexo.twin.landscape import make_landscape_cohort

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    mass = make_landscape_cohort(10, 0)[0].base.body_mass_kg
    emu = subprocess.Popen([sys.executable, "-m", "hipexo", "emulate", "--port", str(port),
                            "--duration", "400", "--mass", f"{mass:.6f}"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(8.0)  # the emulator's imports and twin
        # The shared VM's hypervisor stalls either process for 6-17 ms a few times a minute (a
        # pinned SCHED_FIFO 1 kHz loop doing nothing else sees the same; docs/optimize.md
        # "Live runs"), and the 5-ms stale-sensor limit then faults, correctly, within
        # seconds. The rehearsal runs with a 50-ms limit from a --config file, as `hipexo run`
        # takes it; everything else is the real bridge and the real session.
        cfg = tmp_path / "bridge.toml"
        cfg.write_text("[controller]\nload_cell_stale_s = 0.05\n")
        code = main(["optimize", "--device", f"udp://127.0.0.1:{port}", "--breaths", "twin", *ARGS,
                     "--adaptation", "drift", "--prior", "on",
                     "--config", str(cfg), "--out", str(tmp_path / "out")])
        out = capsys.readouterr()
        assert code == 0, out.err
        res = json.loads(out.out)
        check(res, tmp_path / "out")
        assert res["runtime"]["device"]["lost"] == 0 and res["runtime"]["device"]["corrupt"] == 0
    finally:
        emu.terminate()
        emu.wait(10)


def test_console_status_answers_during_a_live_optimize_run(tmp_path):
    """`--console`: the console of issue 12 serves /api/status while the session runs, and its
    optimiser block is the session's own progress file (evaluations and walking time)."""
    import re
    import urllib.request

    proc = subprocess.Popen(
        [sys.executable, "-m", "hipexo", "optimize", "--device", "sim", "--budget-min", "1",
         "--bout-s", "20", "--baseline-s", "20", "--participant", "P01", "--console",
         "--console-port", "0", "--json", "--out", str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        line = proc.stderr.readline()
        m = re.fullmatch(r"console: http://127\.0\.0\.1:(\d+)/\?token=([\w-]{20,})\n", line)
        assert m, line
        url = f"http://127.0.0.1:{m.group(1)}/api/status?token={m.group(2)}"
        seen, deadline = None, time.monotonic() + 90.0
        while time.monotonic() < deadline and proc.poll() is None:
            with urllib.request.urlopen(url, timeout=10) as r:
                status = json.loads(r.read())
            assert status["mode"] == "live" and status["simulated"]
            prog = status["optimizer"]
            if prog is not None and prog["evaluations"] >= 1:
                seen = prog
                break
            time.sleep(0.5)
        assert seen is not None, "the console never showed the optimiser's progress"
        # the first row is the 20-s Power-Off baseline: 1/3 walking minute, no change (0 %)
        assert seen["walking_min"] == pytest.approx(20.0 / 60.0, abs=0.02)
        assert seen["last"]["estimated_change_pct"] == 0.0
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    res = json.loads(out)
    assert res["faults"] == [] and res["evaluations"] and len(res["evaluations"]) >= seen["evaluations"]
