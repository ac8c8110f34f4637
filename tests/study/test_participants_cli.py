"""`hipexo participants`: the truth of a virtual cohort, as one JSON object, SIMULATED."""

import json

import pytest

from hipexo.cli import main
from hipexo.twin.landscape import make_landscape_cohort


def test_participants_json_is_the_landscape_truth(tmp_path, capsys):
    assert main(["participants", "--n", "10", "--seed", "0", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["simulated"] is True and "SIMULATED" in d["label"] and "planted" in d["note"]
    assert len(d["participants"]) == 10
    truth = make_landscape_cohort(10, 0)[3].truth()
    p = d["participants"][3]
    assert p["optimum"] == pytest.approx(truth["optimum"])
    assert p["achievable_change_pct"] == pytest.approx(truth["achievable_change_pct"])
    assert set(p["optimum"]) == {"onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg"}
    assert {"training_tau_s", "naive_fraction", "assisted_s"} <= set(p["adaptation"])
    c = d["cohort"]  # issue 10's targets
    assert c["optima_strictly_inside"] >= 8
    assert -30 < c["mean_achievable_change_pct"] < -15
    assert -13 < c["mean_paper_best_change_pct"] < -5
    assert json.loads((tmp_path / "participants.json").read_text())["n"] == 10


def test_empirical_optimum_is_a_corner(tmp_path, capsys):
    assert main(["participants", "--n", "3", "--model", "empirical", "--json",
                 "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    p = d["participants"][0]
    assert p["optimum_on_bound"] is True
    assert p["paper_best_change_pct"] == pytest.approx(-1.68 * 0.11 * 44.6 + p["intercept_pct"])


@pytest.mark.parametrize("argv", [["--n", "0"], ["--model", "magic"]])
def test_bad_input_is_one_line_exit_2(argv, tmp_path, capsys):
    assert main(["participants", *argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
