"""`hipexo optimize` on a virtual participant: outputs, JSON keys, one-line errors."""

import json

import pandas as pd
import pytest

from hipexo.cli import main
from hipexo.config.defaults import SIMULATED_LABEL


def run(capsys, *args):
    code = main(["optimize", *args])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_virtual_session_writes_rows_progress_and_summary(tmp_path, capsys):
    code, out, err = run(capsys, "--participant", "P02", "--seed", "3", "--optimizer", "random",
                         "--budget-min", "6", "--bout-s", "60", "--baseline-s", "60",
                         "--out", str(tmp_path), "--json")
    assert code == 0, err
    res = json.loads(out)
    for key in ("best", "walking_min", "evaluations", "faults", "simulated",
                "achievable_change_pct", "paper_best_change_pct"):
        assert key in res
    assert res["simulated"] is True and res["label"] == SIMULATED_LABEL
    assert set(res["best"]) >= {"params", "estimated_change_pct", "true_change_pct"}
    assert res["walking_min"] == pytest.approx(6.0)
    rows = pd.read_csv(tmp_path / "evaluations.csv", comment="#")
    assert len(rows) == len(res["evaluations"]) == 6  # baseline + 5 one-minute bouts
    assert (tmp_path / "evaluations.csv").read_text().startswith(f"# {SIMULATED_LABEL}")
    # the true column of the best is the truth of the incumbent's delivered profile
    assert rows["incumbent_true_change_adapted_pct"].iloc[-1] == pytest.approx(res["best"]["true_change_pct"])
    prog = json.loads((tmp_path / "optimize_progress.json").read_text())
    assert prog["evaluations"] == 6 and prog["simulated"] is True
    assert prog["walking_min"] == pytest.approx(6.0)
    assert set(prog["incumbent"]) == {"params", "estimated_change_pct", "se_pct"}
    assert (tmp_path / "convergence.png").stat().st_size > 10_000


@pytest.mark.parametrize(("args", "message"), [
    (["--params", "onset,speed"], "unknown parameter 'speed'"),
    (["--params", "end", "--bounds", "end=60:40"], "out of order"),
    (["--params", "mag", "--bounds", "mag=0:0.9"], "above the device ceiling"),
    (["--mag-max", "2"], "above the device ceiling"),
    (["--optimizer", "nelder"], "unknown optimizer"),
    (["--bout-policy", "sometimes"], "unknown bout policy"),
    (["--budget-min", "1.5"], "leaves no time"),
    (["--participant", "Pxy"], "--participant"),
    (["--config", "x.toml"], "--config needs a live session"),
])
def test_bad_input_is_one_line_exit_2(tmp_path, capsys, args, message):
    code, _, err = run(capsys, *args, "--out", str(tmp_path))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_resume_of_a_folder_without_a_session_is_one_line(tmp_path, capsys):
    code, _, err = run(capsys, "--resume", str(tmp_path))
    assert code == 2 and "no session.json" in err


@pytest.mark.parametrize(("args", "message"), [
    (["--console"], "needs a live session"),
    (["--device", "sim", "--console-port", "8000"], "needs --console"),
    (["--device", "sim", "--console", "--console-port", "70000"], "0-65535"),
])
def test_console_options_reject_bad_input_with_one_line(args, message, capsys, tmp_path):
    assert main(["optimize", "--budget-min", "1", *args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
