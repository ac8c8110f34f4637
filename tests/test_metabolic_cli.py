"""`hipexo metabolic` end to end through hipexo.cli.main."""

import datetime as dt
import json

import numpy as np
import pytest

from hipexo.cli import main
from hipexo.twin.breath import simulate_breaths, write_breath_csv

QUIET = dict(noise_cv=0.0, rer_noise_cv=0.0, drift_cv=0.0, tau_cv=0.0, fast_fraction=0.0)
MASS = 65.3
# a 5-min condition at 220 W, then a 2-min condition at 280 W starting at 300 s
SCHEDULE = [(0.0, 300.0, 220.0), (300.0, 420.0, 280.0)]


def run(args, capsys):
    code = main(["metabolic", *map(str, args)])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def run_json(args, capsys, tmp_path):
    code, out, err = run([*args, "--json", "--out", tmp_path / "out"], capsys)
    assert code == 0, err
    return json.loads(out)


@pytest.fixture
def quiet_file(tmp_path):
    return write_breath_csv(simulate_breaths(SCHEDULE, MASS, seed=1, **QUIET), tmp_path / "w.csv")


def test_exp_on_noise_free_two_minute_condition(quiet_file, capsys, tmp_path):
    res = run_json([quiet_file, "--start", 300, "--mass", MASS], capsys, tmp_path)
    assert res["method"] == "exp" and res["tau_s"] == 42.0 and res["equation"] == "brockway"
    assert res["gross_w"] == pytest.approx(280.0, rel=1e-6)
    assert res["gross_w_per_kg"] == pytest.approx(280.0 / MASS, rel=1e-6)
    assert res["initial_w"] == pytest.approx(220.0, rel=1e-6)
    assert res["rer_mean"] == pytest.approx(0.85, rel=1e-6)
    assert res["rer_flagged_windows"] == [] and res["dropped_rows"] == 0
    assert 30 <= res["breaths"] <= 50  # 2 min at ~3 s per breath
    assert res["simulated"] is True and "SIMULATED" in res["label"]
    with open(res["plot"], "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_mean_rest_net_and_mass_from_file(quiet_file, capsys, tmp_path):
    rest = write_breath_csv(simulate_breaths([(0.0, 300.0, 91.0)], MASS, seed=2, **QUIET),
                            tmp_path / "rest.csv")
    res = run_json([quiet_file, "--method", "mean", "--end", 300, "--rest", rest], capsys,
                   tmp_path)
    assert res["body_mass_kg"] == MASS  # from the file's "# body_mass_kg" comment
    assert res["gross_w"] == pytest.approx(220.0, rel=1e-6)
    assert res["rest_w"] == pytest.approx(91.0, rel=1e-6)
    assert res["net_w_per_kg"] == pytest.approx((220.0 - 91.0) / MASS, rel=1e-6)
    assert res["tau_s"] is None


def test_equation_choice_and_fitted_tau(quiet_file, capsys, tmp_path):
    res = run_json([quiet_file, "--start", 300, "--equation", "peronnet", "--tau-fit"], capsys,
                   tmp_path)
    # gases were made from Brockway at RER 0.85: Peronnet scales power by
    # (16.89 + 4.84 x 0.85) / (16.58 + 4.51 x 0.85) = 21.004 / 20.4135
    assert res["gross_w"] == pytest.approx(280.0 * 21.004 / 20.4135, rel=1e-6)
    assert res["tau_fitted"] is True and res["tau_s"] == pytest.approx(42.0, rel=1e-3)


def test_noisy_two_minute_estimate_within_its_error(tmp_path, capsys):
    path = write_breath_csv(simulate_breaths(SCHEDULE, MASS, seed=3), tmp_path / "n.csv")
    res = run_json([path, "--start", 300], capsys, tmp_path)
    assert abs(res["gross_w"] - 280.0) < 4 * res["gross_w_se"] + 0.03 * 280.0
    assert 0.0 < res["gross_w_se"] < 15.0


def test_rer_above_one_is_flagged(tmp_path, capsys):
    t = np.arange(3.0, 300.0, 3.0)
    vco2 = np.where((t > 150) & (t < 240), 1320.0, 1020.0)  # RER 1.1 between 150 and 240 s
    lines = ["time_s,vo2_ml_per_min,vco2_ml_per_min"] + [f"{a},1200,{b}" for a, b in zip(t, vco2, strict=True)]
    path = tmp_path / "rer.csv"
    path.write_text("\n".join(lines) + "\n")
    res = run_json([path, "--method", "mean", "--mass", 70], capsys, tmp_path)
    # final 2 min = (177, 297] s, first breath 180 s; 30-s windows 180-210 and 210-240 hold
    # only RER 1.1 breaths (153..237 s), 240-270 none
    assert [(w["start_s"], w["end_s"]) for w in res["rer_flagged_windows"]] == [(180.0, 240.0)]
    assert res["rer_flagged_windows"][0]["rer_max"] == pytest.approx(1.1)
    assert res["simulated"] is False and "label" not in res


def test_cosmed_xlsx_end_to_end_with_weight_from_file(tmp_path, capsys):
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "Data"
    for r, (label, value) in enumerate([("ID code:", "P01"), ("Weight (Kg):", 72.0)], start=1):
        ws.cell(r, 1, label)
        ws.cell(r, 2, value)
    for j, (name, unit) in enumerate([("t", "s"), ("VO2", "mL/min"), ("VCO2", "mL/min")]):
        ws.cell(1, 10 + j, name)
        ws.cell(2, 10 + j, unit)
    for k in range(50):  # steady 1200 / 1020 mL/min = 20 / 17 mL/s
        cell = ws.cell(4 + k, 10, dt.time(0, (3 * k + 3) // 60, (3 * k + 3) % 60))
        cell.number_format = "h:mm:ss"
        ws.cell(4 + k, 11, 1200.0)
        ws.cell(4 + k, 12, 1020.0)
    wb.save(tmp_path / "k5.xlsx")
    res = run_json([tmp_path / "k5.xlsx", "--method", "mean"], capsys, tmp_path)
    assert res["format"] == "cosmed-xlsx" and res["body_mass_kg"] == 72.0
    assert res["gross_w"] == pytest.approx(16.58 * 20 + 4.51 * 17)  # 408.27 W
    assert res["gross_w_per_kg"] == pytest.approx(408.27 / 72.0)


def test_human_summary_and_help(quiet_file, capsys, tmp_path):
    code, out, err = run([quiet_file, "--start", 300, "--out", tmp_path / "o"], capsys)
    assert code == 0 and "gross_w" in out and err == ""
    assert (tmp_path / "o" / "metabolic.png").is_file()
    code, out, _ = run(["--help"], capsys)
    assert code == 0 and "--rest" in out and "--method" in out


@pytest.mark.parametrize(
    "extra, phrase",
    [
        (["--method", "median"], "--method must be exp or mean"),
        (["--equation", "harris"], "--equation must be one of"),
        (["--start", 300, "--end", 200], "must be after"),
        (["--start", 330, "--method", "mean"], "mean method needs"),
        (["--mass", -3], "Invalid value for --mass"),
        (["--method", "mean", "--tau-fit"], "--tau-fit applies"),
    ],
)
def test_bad_options_exit_2_with_one_line(quiet_file, capsys, tmp_path, extra, phrase):
    code, out, err = run([quiet_file, *extra, "--json", "--out", tmp_path / "o"], capsys)
    assert code == 2 and out == ""
    assert phrase in err and err.count("\n") == 1


def test_no_body_mass_anywhere_exit_2(tmp_path, capsys):
    path = tmp_path / "nomass.csv"
    rows = "\n".join(f"{3 * i},1200,1000" for i in range(1, 60))
    path.write_text("time_s,vo2_ml_per_min,vco2_ml_per_min\n" + rows + "\n")
    code, _, err = run([path, "--json"], capsys)
    assert code == 2 and "give --mass" in err and str(path) in err


def test_short_rest_file_is_named_in_the_error(quiet_file, tmp_path, capsys):
    rest = write_breath_csv(simulate_breaths([(0.0, 90.0, 91.0)], MASS, seed=2), tmp_path / "r.csv")
    code, out, err = run([quiet_file, "--start", 300, "--rest", rest, "--json"], capsys)
    assert code == 2 and out == ""
    assert f"{rest} (rest):" in err and "mean method needs" in err
