"""`hipexo study` end to end on a miniature of the paper's protocol (--time-scale 0.1).

A time-scaled virtual study compresses durations *and* the metabolic kinetics and breath
intervals (docs/study.md), so its statistics behave like the full protocol's; the full default
study runs in `test_full_default_study` when HIPEXO_FULL_STUDY=1 (about 40 s on 2 cores).
"""

import json
import os
import shutil
import time

import numpy as np
import pandas as pd
import pytest
from scipy.io import loadmat

from hipexo.cli import main
from hipexo.study.protocol import check_schedule, read_schedule

KEYS = ("participants", "conditions", "model", "best_condition", "paired_tests", "report")
STATS_KEYS = ("participants", "conditions", "model", "biomech_models", "best_condition",
              "paired_tests")


def _run(argv, capsys=None):
    rc = main(argv)
    out = capsys.readouterr() if capsys else None
    return rc, out


@pytest.fixture(scope="module")
def virtual(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "virtual"
    t0 = time.perf_counter()
    assert main(["study", "--time-scale", "0.1", "--out", str(out), "--json"]) == 0
    wall = time.perf_counter() - t0
    return out, json.loads((out / "results.json").read_text()), wall


def test_json_keys_and_the_papers_trend(virtual):
    out, s, wall = virtual
    for key in KEYS:
        assert key in s
    assert s["participants"] == 10 and s["simulated"] is True
    assert [c["condition"] for c in s["conditions"]][:2] == ["T21-M06", "T28-M06"]
    assert len(s["conditions"]) == 12
    m = s["model"]
    assert set(m) >= {"terms", "coefficients", "se", "p_values", "df_method"}
    # the paper's trend (planted in the landscape model; kept in most seeds, docs/study.md):
    # the fitted model predicts a larger reduction at the late strong condition than at the
    # early weak one, and that reduction is significant
    def predict(mag, tim):
        x = {"Mag:Tim2": mag * tim * tim, "Mag:Tim": mag * tim, "Mag": mag, "(Intercept)": 1.0}
        return sum(m["coefficients"][t] * x[t] for t in m["terms"])

    assert predict(0.12, 49) < predict(0.06, 21) - 2.0 and predict(0.12, 49) < 0
    assert min(m["p_values"].values()) < 0.05
    assert "residual" in m["df_method"] and m["df"] == m["n_obs"] - len(m["terms"])
    assert set(s["biomech_models"]) == {"hip_moment", "preload", "push_off",
                                        "preload_burst_mean", "push_off_burst_mean"}
    # the exo takes over part of the hip extension moment: the intercept is the unassisted
    # walker's 0.36 Nm/kg (paper: 0.361) and the moment falls with assistance
    hm = s["biomech_models"]["hip_moment"]
    assert hm["coefficients"]["(Intercept)"] == pytest.approx(0.361, abs=0.02)
    conds = {c["condition"]: c for c in s["conditions"]}
    assert conds["T49-M12"]["hip_bio_moment_mean_nm_per_kg_mean"] < \
        conds["Power-Off"]["hip_bio_moment_mean_nm_per_kg_mean"] - 0.02
    # delivered profiles (paper: 24.8 +- 1.3 % to 49.6 +- 1.1 %, 0.048 and 0.110 Nm/kg)
    assert 21 < conds["T21-M06"]["delivered_end_timing_pct_mean"] < 27
    assert 46 < conds["T49-M12"]["delivered_end_timing_pct_mean"] < 53
    assert 0.04 < conds["T21-M06"]["delivered_magnitude_nm_per_kg_mean"] < 0.06
    assert 0.10 < conds["T49-M12"]["delivered_magnitude_nm_per_kg_mean"] < 0.12
    best = s["best_condition"]
    assert best["condition"].startswith("T") and best["metabolic_change_pct"] < 0
    # No-Exo below Power-Off by the model's penalty (1/1.156 - 1 = -13.5 %), within noise
    assert conds["No-Exo"]["metabolic_change_pct_mean"] == pytest.approx(-13.5, abs=6)
    tests = [t for t in s["paired_tests"] if t["variable"] == "net_metabolic_w_per_kg"]
    assert len(tests) == 20 and {t["reference"] for t in tests} == {"Power-Off", "No-Exo"}
    # files: tables, MATLAB, figures, a self-contained report labelled SIMULATED
    trials = pd.read_parquet(out / "trials.parquet")
    assert len(trials) == 120 and trials.simulated.all()
    pd.testing.assert_frame_equal(trials, pd.read_csv(out / "trials.csv"), check_dtype=False,
                                  rtol=1e-8)
    mat = loadmat(out / "results.mat", simplify_cells=True)
    assert mat["models"]["metabolic"]["df_method"] == m["df_method"]
    np.testing.assert_allclose(np.atleast_1d(mat["models"]["metabolic"]["coefficients"]),
                               [m["coefficients"][t] for t in m["terms"]])
    for name in ("fig3_profiles", "fig5_metabolic", "fig6_biomechanics"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000
        assert (out / "figures" / f"{name}.svg").exists()
    html = (out / "report.html").read_text()
    assert "SIMULATED" in html and html.count("data:image/png;base64,") == 3
    assert check_schedule(read_schedule(out / "data" / "schedule.csv")) == []


def test_data_reproduces_the_virtual_studys_statistics_exactly(virtual, tmp_path, capsys):
    out, s, _ = virtual
    # --data takes the virtual study's OUT folder (or its data/ subfolder)
    rc, cap = _run(["study", "--data", str(out), "--out", str(tmp_path / "re"), "--json"], capsys)
    assert rc == 0, cap.err
    again = json.loads(cap.out)  # exactly one JSON object on stdout
    for key in STATS_KEYS:
        assert again[key] == s[key], key
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "re" / "trials.csv"),
                                  pd.read_csv(out / "trials.csv"))


def test_interrupted_study_resumes_without_redoing_finished_trials(virtual):
    out, s, _ = virtual
    (out / "cache" / "P03__T35-M12.json").unlink()  # killed before its result was stored
    (out / "data" / "P07" / "No-Exo" / "trial.json").unlink()  # killed mid-trial
    assert main(["study", "--time-scale", "0.1", "--out", str(out), "--json"]) == 0
    again = json.loads((out / "results.json").read_text())
    assert again["timing"]["trials_run"] == 2 and again["timing"]["trials_cached"] == 118
    for key in STATS_KEYS:
        assert again[key] == s[key], key
    # a different study cannot silently reuse this folder
    assert main(["study", "--time-scale", "0.1", "--seed", "1", "--out", str(out)]) == 2


def test_dask_scheduler_runs_the_trials(tmp_path, capsys):
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:
        rc, cap = _run(["study", "--participants", "2", "--time-scale", "0.1", "--out",
                        str(tmp_path / "d"), "--scheduler", cluster.scheduler_address, "--json"],
                       capsys)
    assert rc == 0, cap.err
    s = json.loads(cap.out)
    assert s["timing"]["trials_run"] == 24 and s["timing"]["workers"] == "dask"
    assert s["participants"] == 2 and len(list((tmp_path / "d" / "cache").glob("*.json"))) == 24


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    cases = [
        ["study", "--data", str(tmp_path / "nope"), "--out", str(tmp_path / "o1")],
        ["study", "--model", "magic", "--out", str(tmp_path / "o2")],
        ["study", "--time-scale", "0", "--out", str(tmp_path / "o3")],
        ["study", "--participants", "1", "--time-scale", "0.1", "--out", str(tmp_path / "o3b")],
        ["study", "--scheduler", "tcp://127.0.0.1:9", "--participants", "2", "--time-scale",
         "0.1", "--out", str(tmp_path / "o4")],
    ]
    for argv in cases:
        rc, cap = _run(argv, capsys)
        assert rc == 2, (argv, cap.err)
        assert cap.err.startswith("hipexo: error:") and cap.err.count("\n") == 1
    # a recorded study folder missing one breath file names that file
    rc, _ = _run(["study", "--plan", "--participants", "2", "--out", str(tmp_path / "rec")], capsys)
    pd.DataFrame({"participant": ["P01", "P02"], "body_mass_kg": [60.0, 70.0]}).to_csv(
        tmp_path / "rec" / "participants.csv", index=False)
    rc, cap = _run(["study", "--data", str(tmp_path / "rec"), "--out", str(tmp_path / "o5")], capsys)
    assert rc == 2 and "breath.csv: no such file" in cap.err
    # malformed study.json values and a schedule without measured trials name the file
    study_json = tmp_path / "rec" / "study.json"
    for text, phrase in (('{"format": "hipexo-study", "time_scale": "fast"}', "time_scale must be"),
                         ('{"format": "hipexo-study", "belt_speed_m_per_s": null}', "belt_speed"),
                         ("[1, 2]", "not a hipexo study")):
        study_json.write_text(text)
        rc, cap = _run(["study", "--data", str(tmp_path / "rec"), "--out", str(tmp_path / "o6")], capsys)
        assert rc == 2 and "study.json" in cap.err and phrase in cap.err, cap.err
        assert cap.err.count("\n") == 1
    study_json.unlink()
    sched = tmp_path / "rec" / "schedule.csv"
    sched.write_text("\n".join(sched.read_text().splitlines()[:2]) + "\n")
    rc, cap = _run(["study", "--data", str(tmp_path / "rec"), "--out", str(tmp_path / "o7")], capsys)
    assert rc == 2 and "no measured block trials" in cap.err, cap.err


def test_plan_writes_the_session_schedule(tmp_path, capsys):
    rc, cap = _run(["study", "--plan", "--participants", "3", "--seed", "4", "--out",
                    str(tmp_path), "--json"], capsys)
    assert rc == 0
    plan = json.loads(cap.out)
    sched = read_schedule(plan["schedule"])
    assert sched.participant.nunique() == 3 and check_schedule(sched) == []


@pytest.mark.skipif(not os.environ.get("HIPEXO_FULL_STUDY"), reason="set HIPEXO_FULL_STUDY=1")
def test_full_default_study(tmp_path, capsys):
    t0 = time.perf_counter()
    rc, cap = _run(["study", "--out", str(tmp_path / "full"), "--json"], capsys)
    wall = time.perf_counter() - t0
    assert rc == 0, cap.err
    s = json.loads(cap.out)
    m = s["model"]
    assert min(m["p_values"].values()) < 0.05
    assert wall < 120.0, s["timing"]
    shutil.rmtree(tmp_path / "full")
