"""`hipexo metabolic` on a lab's first files: short trials warn, separators are detected.

Numbers checked against a hand calculation: constant VO2 1000.5 mL/min and VCO2 800.2 mL/min
give Brockway 16.58 VO2 + 4.51 VCO2 (mL/s) = 16.58 * 16.675 + 4.51 * 13.3367 = 336.62 W.
"""

import json

import pytest

from hipexo.cli import main

BROCKWAY_W = 16.58 * 1000.5 / 60 + 4.51 * 800.2 / 60


def _write(path, sep, dec, times, header=("time_s", "vo2_ml_per_min", "vco2_ml_per_min")):
    rows = [sep.join(header)]
    rows += [sep.join([str(t), "1000.5".replace(".", dec), "800.2".replace(".", dec)]) for t in times]
    path.write_text("\n".join(rows) + "\n")
    return path


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out


def test_short_trial_warns_on_stderr_and_in_json(tmp_path, capsys):
    f = _write(tmp_path / "short.csv", ",", ".", range(0, 18, 3))  # 15 s, 6 breaths
    rc, out = _run(capsys, ["metabolic", str(f), "--mass", "70", "--out", str(tmp_path / "o"), "--json"])
    assert rc == 0
    res = json.loads(out.out)
    assert res["gross_w"] == pytest.approx(BROCKWAY_W, rel=1e-9)
    assert len(res["warnings"]) == 2
    assert "less than 2 tau (84 s)" in res["warnings"][0] and "6 breaths" in res["warnings"][1]
    assert out.err.count("warning:") == 2


def test_six_minute_trial_has_no_warning(tmp_path, capsys):
    f = _write(tmp_path / "long.csv", ",", ".", range(0, 363, 3))
    for method in ("exp", "mean"):
        rc, out = _run(capsys, ["metabolic", str(f), "--mass", "70", "--method", method,
                                "--out", str(tmp_path / "o"), "--json"])
        assert rc == 0 and json.loads(out.out)["warnings"] == [] and "warning" not in out.err


@pytest.mark.parametrize("sep,dec", [(";", ","), ("\t", ","), (";", ".")])
def test_separators_and_decimal_commas_give_the_same_number(tmp_path, capsys, sep, dec):
    f = _write(tmp_path / "x.csv", sep, dec, range(0, 363, 3))
    rc, out = _run(capsys, ["metabolic", str(f), "--mass", "70", "--out", str(tmp_path / "o"), "--json"])
    assert rc == 0, out.err
    assert json.loads(out.out)["gross_w"] == pytest.approx(BROCKWAY_W, rel=1e-9)


def test_semicolon_file_without_units_names_the_time_column(tmp_path, capsys):
    f = _write(tmp_path / "x.csv", ";", ",", range(0, 60, 3), header=("Time", "VO2", "VCO2"))
    rc, out = _run(capsys, ["metabolic", str(f), "--mass", "70", "--out", str(tmp_path / "o")])
    assert rc == 2
    assert "no VO2 column" not in out.err and "'time' does not name its unit" in out.err
