"""Exit 0 with nonsense is closed: inputs and results outside the physical ranges are refused
with the likely cause and the flag that fixes it. Each case was exit 0 before the layer."""

import json

import numpy as np
import pytest
from fuzz_files import (
    MASS_KG,
    assert_contract,
    breath_csv_text,
    cli,
    write_breath_xlsx,
    write_grf_c3d,
    write_grf_mot,
    write_moments_sto,
)

from hipexo.errors import InputError


def _exit2(argv, *needles):
    code, out, err = cli(argv)
    assert_contract(code, out, err)
    assert code == 2, f"exit {code}: {out[-400:]}"
    for n in needles:
        assert n in err, err
    return err


# --- breath files -----------------------------------------------------------------------------
def _breath(tmp_path, text, name="b.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def test_ml_per_min_under_an_l_per_min_header(tmp_path):
    f = _breath(tmp_path, breath_csv_text("time_s,vo2_l_per_min,vco2_l_per_min"))
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "b.csv", "mL/min", "units")


@pytest.mark.parametrize("mass,hint", [("70000", "grams"), ("0.07", "kg")])
def test_body_mass_in_the_file_outside_the_range(tmp_path, mass, hint):
    f = _breath(tmp_path, breath_csv_text(comments=(f"# body_mass_kg: {mass}",)))
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "body mass", hint, "--mass")


@pytest.mark.parametrize("mass", ["70000", "0.07", "5", "1e9"])
def test_mass_flag_outside_the_range(tmp_path, mass):
    f = _breath(tmp_path, breath_csv_text())
    _exit2(["metabolic", f, "--method", "mean", "--mass", mass, "--out", tmp_path / "o"], "--mass")


def test_two_mass_lines(tmp_path):
    f = _breath(tmp_path, breath_csv_text(comments=("# body_mass_kg: 70", "# body_mass_kg: 82")))
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "70", "82", "--mass")


def test_all_zero_gas(tmp_path):
    f = _breath(tmp_path, breath_csv_text(scale=0.0))
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "VO2")


def test_huge_values_overflow(tmp_path):
    f = _breath(tmp_path, breath_csv_text(scale=1e305))
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "VO2")


def test_true_false_cells_in_xlsx(tmp_path):
    import openpyxl

    path = write_breath_xlsx(tmp_path / "b.xlsx")
    wb = openpyxl.load_workbook(path)
    ws = wb.active
    for r in range(2, ws.max_row + 1):
        ws.cell(r, 2).value = r % 2 == 0
    wb.save(path)
    _exit2(["metabolic", path, "--mass", "70", "--method", "mean", "--out", tmp_path / "o"],
           "b.xlsx", "True")


def test_decimal_commas_in_a_comma_separated_file(tmp_path):
    from fuzz_files import breath_rows

    t, vo2, vco2 = breath_rows(vo2_ml_per_min=1.0)  # L/min values, 1.0 L/min
    body = "\n".join(f"{a:.0f},{b:.3f},{c:.3f}".replace(".", "#").replace(",", ",").replace("#", ",")
                     for a, b, c in zip(t, vo2, vco2, strict=True))
    f = _breath(tmp_path, "# body_mass_kg: 70\ntime_s,vo2_l_per_min,vco2_l_per_min\n" + body + "\n")
    _exit2(["metabolic", f, "--method", "mean", "--out", tmp_path / "o"], "b.csv")


def test_result_check_names_the_cause():
    """A gross metabolic power of 2542 W/kg (mL/min read as L/min) is refused by the result check."""
    from hipexo.config import plausibility as P

    with pytest.raises(InputError, match=r"2542 W/kg .*units"):
        P.check_metabolic_w_per_kg(2542.0, "f.csv")
    P.check_metabolic_w_per_kg(4.9, "f.csv")  # brisk walking


# --- GRF and moments ----------------------------------------------------------------------------
def _biomech(tmp_path, grf, *extra):
    return ["biomech", "--grf", grf, "--right", "R_v", "--left", "L_v", *extra, "--out", tmp_path / "o"]


@pytest.mark.parametrize("unit,scale", [("lbf", 1 / 4.44822), ("kgf", 1 / 9.80665)])
def test_grf_in_lbf_or_kgf(tmp_path, unit, scale):
    grf = write_grf_mot(tmp_path / "g.mot", scale=scale)
    _exit2(_biomech(tmp_path, grf), "g.mot", "lbf", "kgf", "--mass")


def test_grf_in_lbf_with_a_given_mass(tmp_path):
    grf = write_grf_mot(tmp_path / "g.mot", scale=1 / 4.44822)
    _exit2(_biomech(tmp_path, grf, "--mass", "70"), "g.mot", "body weight", "lbf")


def test_moments_in_newton_millimetres(tmp_path):
    grf = write_grf_mot(tmp_path / "g.mot")
    mom = write_moments_sto(tmp_path / "m.sto", scale=1000.0)
    _exit2(_biomech(tmp_path, grf, "--moments", mom), "m.sto", "N mm")


def test_wrong_up_axis_of_a_c3d(tmp_path):
    """Issue 13's case: a wrong --up-axis gave exit 0 with a body of grams and huge W/kg."""
    c3d = write_grf_c3d(tmp_path / "g.c3d")
    _exit2(["biomech", "--grf", c3d, "--right", "1", "--left", "2", "--up-axis", "x",
            "--forward-axis", "y", "--out", tmp_path / "o"], "--up-axis")


def test_right_results_pass(tmp_path):
    grf = write_grf_mot(tmp_path / "g.mot")
    code, out, err = cli(_biomech(tmp_path, grf, "--moments", write_moments_sto(tmp_path / "m.sto"),
                                  "--json"))
    assert code == 0, err
    res = json.loads(out)
    assert res["mass_kg"] == pytest.approx(MASS_KG, rel=1e-3)


def test_stance_fraction_and_work_per_stride():
    """The checks on their own, against hand-made numbers: 62 % stance passes; a leg on the
    ground 99 % of the stride (a force offset, the wrong axis) or 2 J/kg of collision work per
    stride at 70 kg (140 J, five times walking's) are refused."""
    from hipexo.config import plausibility as P

    hs = np.array([0.0, 1.1, 2.2])
    P.check_stance_fraction(hs, np.array([0.682, 1.782]), "g", "r")
    with pytest.raises(InputError, match=r"stance .*99"):
        P.check_stance_fraction(hs, np.array([1.089, 2.189]), "g", "r")
    P.check_work_per_stride({"collision": np.array([-28.0, -30.0])}, 70.0, "g", "r")
    with pytest.raises(InputError, match=r"collision .*J/kg"):
        P.check_work_per_stride({"collision": np.array([-480.0, -500.0])}, 70.0, "g", "r")


# --- study participants ---------------------------------------------------------------------
@pytest.mark.parametrize("mass", [1e9, 5.0, 70000.0])
def test_participant_masses(tmp_path, mass):
    from test_bad_readers import _study

    root = _study(tmp_path / "s", masses=(mass,))
    _exit2(["study", "--data", root, "--out", tmp_path / "o"], "participants.csv", "body mass")
