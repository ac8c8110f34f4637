"""Evaluation-time policy; the growing-file breath source's safe stop; the progress file."""

import json
import threading
import time

import numpy as np
import pytest

from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.live import FileBreaths
from hipexo.optimize.loop import SessionEnded
from hipexo.optimize.store import write_progress
from hipexo.twin.breath import simulate_breaths, write_breath_csv


def test_adaptive_bouts_lengthen_when_candidates_are_close_and_shorten_when_far():
    pol = BoutPolicy("adaptive", 90.0, min_s=60.0, max_s=180.0)
    assert pol.next_bout_s([], [], None) == 90.0
    close = pol.next_bout_s([-10.0, -10.5, -9.8, -10.2], [1.0] * 4, 90.0)  # spread 0.7 < 2 SE
    far = pol.next_bout_s([-2.0, -15.0, -8.0, -20.0], [1.0] * 4, 90.0)  # spread 18 > 6 SE
    assert (close, far) == (135.0, 60.0)
    assert pol.next_bout_s([-10.0, -10.5, -9.8, -10.2], [1.0] * 4, 150.0) == 180.0  # capped
    assert BoutPolicy("fixed", 120.0).next_bout_s([-1.0, -30.0], [1.0, 1.0], 120.0) == 120.0


def test_a_breath_file_that_stops_growing_is_a_safe_stop(tmp_path):
    df = simulate_breaths([(0.0, 40.0, 300.0)], 70.0, seed=1)
    path = write_breath_csv(df, tmp_path / "gas.csv")
    src = FileBreaths(path, 0.0, 1.0, 70.0, 1.4)
    t = time.monotonic()
    with pytest.raises(SessionEnded, match="stopped growing for 1 s: safe stop"):
        src.bout(None, 0.0, 60.0, 1, lambda: None)  # the file ends at 40 s and never grows
    assert time.monotonic() - t < 5.0


def test_a_growing_breath_file_is_tailed_until_the_bout_is_covered(tmp_path):
    df = simulate_breaths([(0.0, 30.0, 200.0), (30.0, 135.0, 320.0)], 70.0, seed=2, noise_cv=0.0,
                          rer_noise_cv=0.0, drift_cv=0.0, tau_cv=0.0, fast_fraction=0.0)
    path = tmp_path / "gas.csv"
    write_breath_csv(df[df.time_s <= 60.0], path)
    src = FileBreaths(path, 0.0, 10.0, 70.0, 1.4)

    def grow():
        time.sleep(1.2)
        write_breath_csv(df, path)  # the analyser has recorded the rest

    th = threading.Thread(target=grow)
    th.start()
    est, *_ = src.bout(None, 30.0, 120.0, 1, lambda: None)
    th.join()
    assert est.net_w_per_kg == pytest.approx(320.0 / 70.0 - 1.4, rel=1e-6)


def test_progress_file_has_the_consoles_keys(tmp_path):
    row = {"walking_min": 4.0, "onset_pct": 90.0, "peak_pct": 17.0, "end_pct": 44.6,
           "magnitude_nm_per_kg": 0.11, "estimated_change_pct": -5.0, "se_pct": 1.0,
           "incumbent_onset_pct": 90.0, "incumbent_peak_pct": 17.0, "incumbent_end_pct": 44.6,
           "incumbent_magnitude_nm_per_kg": 0.11, "incumbent_estimated_change_pct": -5.0,
           "incumbent_se_pct": 1.0}
    write_progress(tmp_path, [row, row], simulated=True)
    d = json.loads((tmp_path / "optimize_progress.json").read_text())
    assert {"evaluations", "walking_min", "last", "incumbent", "simulated"} <= set(d)
    assert d["evaluations"] == 2 and d["incumbent"]["params"]["end_pct"] == 44.6
    assert not list(tmp_path.glob(".*tmp*"))  # written beside, then renamed
    assert np.isfinite(d["last"]["se_pct"])
