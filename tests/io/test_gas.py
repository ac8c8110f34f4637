"""Gas-exchange readers: generic CSV units, Cosmed Omnia/K5 layouts, and a malformed corpus.

The Cosmed files are built here in the layout the Omnia software exports (sheet "Data":
participant metadata as label/value cells in columns A-H, the breath table from column J
with a header row, a units row and a blank row before the breaths).
"""

import datetime as dt

import numpy as np
import pytest

from hipexo.cli import main
from hipexo.errors import InputError
from hipexo.io.gas import read_gas_file

HEADER = ["t", "Rf", "VT", "VE", "IV", "VO2", "VCO2", "RQ", "VO2/Kg", "METS", "HR", "Phase",
          "Marker"]
UNITS = ["s", "1/min", "L", "L/min", "L", "mL/min", "mL/min", "---", "mL/min/Kg", "---", "bpm",
         "---", "---"]
META_AB = [("ID code:", "P01"), ("Last name:", "Doe"), ("First name:", "Jane"),
           ("Sex:", "Female"), ("Age:", 27), ("Height (cm):", 166), ("Weight (Kg):", 65.3),
           ("D.O.B.:", "01/01/1997")]
META_DE = [("Test date", "14/12/2026"), ("Test time", "10:02:03"), ("N. of steps", 3)]
META_GH = [("Barometric pressure", 760), ("Ambient Temp.", 22.5)]
TABLE_COL = 9  # column J


def breaths(n=40):
    """(t_s, VO2 mL/min, VCO2 mL/min): breaths every 3 s, VO2 1200 + 10 k, VCO2 1000 + 8 k."""
    k = np.arange(n)
    return [(3.0 * (i + 1), 1200.0 + 10 * i, 1000.0 + 8 * i) for i in k]


def clock(t_s):
    t = int(round(t_s))
    return f"{t // 3600}:{t // 60 % 60:02d}:{t % 60:02d}"


def cosmed_grid(rows, header=HEADER, units=UNITS, time_cell=clock, extra=None):
    """The Omnia "Data" sheet as a list of rows (None = empty cell)."""
    n_rows = 3 + len(rows)
    width = TABLE_COL + len(header)
    grid = [[None] * width for _ in range(max(n_rows, len(META_AB)))]
    for col, meta in ((0, META_AB), (3, META_DE), (6, META_GH)):
        for r, (label, value) in enumerate(meta):
            grid[r][col], grid[r][col + 1] = label, value
    grid[0][TABLE_COL:] = header
    if units is not None:
        grid[1][TABLE_COL:] = units
    start = 3 if units is not None else 1
    for k, (t, vo2, vco2) in enumerate(rows):
        values = {"t": time_cell(t), "VO2": vo2, "VCO2": vco2, "RQ": round(vco2 / vo2, 2),
                  "Rf": 20.0, "HR": 110, "Phase": "EXERCISE", "VO2/Kg": round(vo2 / 65.3, 1)}
        values.update(extra(k) if extra else {})
        for j, name in enumerate(header):
            grid[start + k][TABLE_COL + j] = values.get(name)
    return grid


def write_xlsx(path, grid, time_format=True):
    import openpyxl

    wb = openpyxl.Workbook()
    wb.active.title = "Results"  # Omnia writes several sheets; breaths live in "Data"
    ws = wb.create_sheet("Data")
    for r, row in enumerate(grid, start=1):
        for c, value in enumerate(row, start=1):
            if value is None:
                continue
            cell = ws.cell(row=r, column=c, value=value)
            if isinstance(value, dt.time) and time_format:
                cell.number_format = "h:mm:ss"
    wb.save(path)
    return path


def write_text(path, grid, delimiter=",", decimal_comma=False):
    def fmt(v):
        if v is None:
            return ""
        if isinstance(v, float) and decimal_comma:
            return f"{v:g}".replace(".", ",")
        return str(v)

    path.write_text("\n".join(delimiter.join(fmt(v) for v in row) for row in grid) + "\n")
    return path


def as_time(t_s):
    whole = int(t_s)
    return dt.time(whole // 3600, whole // 60 % 60, whole % 60, int(round((t_s - whole) * 1e6)))


def check_values(df, rows):
    t, vo2, vco2 = np.array(rows).T
    np.testing.assert_allclose(df["time_s"], t, atol=1e-3)
    np.testing.assert_allclose(df["vo2_ml_per_s"], vo2 / 60.0, rtol=1e-12)
    np.testing.assert_allclose(df["vco2_ml_per_s"], vco2 / 60.0, rtol=1e-12)


# --- generic CSV ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "names, scale",
    [
        (("vo2_ml_per_min", "vco2_ml_per_min"), 1.0),  # 1200 mL/min -> 20 mL/s
        (("vo2_l_per_min", "vco2_l_per_min"), 1e-3),  # 1.2 L/min -> 20 mL/s
        (("vo2_ml_per_s", "vco2_ml_per_s"), 1 / 60.0),  # 20 mL/s -> 20 mL/s
    ],
)
def test_generic_csv_units_by_hand(tmp_path, names, scale):
    lines = [f"time_s,{names[0]},{names[1]},hr_bpm"]
    lines += [f"{3 * i},{1200 * scale!r},{1000 * scale!r},100" for i in range(1, 6)]
    path = tmp_path / "g.csv"
    path.write_text("\n".join(lines) + "\n")
    df = read_gas_file(path)
    assert list(df.columns) == ["time_s", "vo2_ml_per_s", "vco2_ml_per_s"]
    np.testing.assert_allclose(df["vo2_ml_per_s"], 20.0, rtol=1e-12)
    np.testing.assert_allclose(df["vco2_ml_per_s"], 1000.0 / 60.0, rtol=1e-12)
    assert df.attrs["format"] == "generic-csv" and df.attrs["simulated"] is False


def test_generic_time_in_minutes_and_xlsx(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text("time_min,vo2_ml_per_min,vco2_ml_per_min\n0.5,1200,1000\n1.5,1260,1000\n")
    np.testing.assert_allclose(read_gas_file(path)["time_s"], [30.0, 90.0])
    grid = [["time_s", "vo2_l_per_min", "vco2_l_per_min"], [3.0, 1.2, 1.0], [6.0, 1.5, 1.2]]
    df = read_gas_file(write_xlsx(tmp_path / "g.xlsx", grid))
    assert df.attrs["format"] == "generic-xlsx"
    np.testing.assert_allclose(df["vo2_ml_per_s"], [20.0, 25.0])


def test_missing_values_dropped_and_counted(tmp_path):
    path = tmp_path / "nan.csv"
    path.write_text(
        "time_s,vo2_ml_per_min,vco2_ml_per_min\n3,1200,1000\n6,,1000\n9,nan,900\n"
        "12,1300,NA\n15,1250,1010\n\n"
    )
    df = read_gas_file(path)
    assert df.attrs["dropped_rows"] == 3  # the trailing blank line is not a breath
    np.testing.assert_allclose(df["time_s"], [3.0, 15.0])


# --- Cosmed Omnia / K5 ----------------------------------------------------------------------
def test_cosmed_xlsx_as_omnia_writes_it(tmp_path):
    rows = [(t + 0.25, vo2, vco2) for t, vo2, vco2 in breaths()]  # sub-second breath times
    path = write_xlsx(tmp_path / "k5.xlsx", cosmed_grid(rows, time_cell=as_time))
    df = read_gas_file(path)
    check_values(df, rows)
    assert df.attrs["format"] == "cosmed-xlsx" and df.attrs["body_mass_kg"] == 65.3
    assert df.attrs["meta"]["ID code"] == "P01" and df.attrs["dropped_rows"] == 0


def test_xlsx_breaths_found_on_a_sheet_not_named_data(tmp_path):
    import openpyxl

    wb = openpyxl.Workbook()
    wb.active.title = "Summary"
    wb.active["A1"] = "nothing here"
    ws = wb.create_sheet("Dati")  # e.g. a localised export
    for r, row in enumerate(cosmed_grid(breaths(5)), start=1):
        for c, v in enumerate(row, start=1):
            if v is not None:
                ws.cell(r, c, v)
    wb.save(tmp_path / "it.xlsx")
    check_values(read_gas_file(tmp_path / "it.xlsx"), breaths(5))


def test_cosmed_xlsx_with_day_fraction_times(tmp_path):
    rows = breaths()
    grid = cosmed_grid(rows, time_cell=lambda t: t / 86400.0)
    check_values(read_gas_file(write_xlsx(tmp_path / "f.xlsx", grid)), rows)


@pytest.mark.parametrize("delimiter, decimal_comma", [(",", False), (";", True), ("\t", False)])
def test_cosmed_csv_variants(tmp_path, delimiter, decimal_comma):
    rows = [(t, vo2 + 0.5, vco2 + 0.25) for t, vo2, vco2 in breaths()]
    path = write_text(tmp_path / "k5.csv", cosmed_grid(rows), delimiter, decimal_comma)
    df = read_gas_file(path)
    check_values(df, rows)
    assert df.attrs["format"] == "cosmed-csv" and df.attrs["body_mass_kg"] == 65.3


def test_cosmed_metadata_rows_above_table_and_mmss(tmp_path):
    rows = breaths(10)
    lines = ["ID code:,P02", "Weight (Kg):,70.5", "", "t,VO2,VCO2,HR", ",mL/min,mL/min,bpm"]
    lines += [f"{int(t) // 60:02d}:{int(t) % 60:02d},{vo2},{vco2},100" for t, vo2, vco2 in rows]
    path = tmp_path / "rows.csv"
    path.write_text("\n".join(lines) + "\n")
    df = read_gas_file(path)
    check_values(df, rows)
    assert df.attrs["body_mass_kg"] == 70.5


def test_cosmed_units_in_litres_and_without_units_row(tmp_path):
    rows = breaths(8)
    units = [u if u != "mL/min" else "L/min" for u in UNITS]
    litres = [(t, vo2 / 1000.0, vco2 / 1000.0) for t, vo2, vco2 in rows]
    check_values(read_gas_file(write_text(tmp_path / "l.csv", cosmed_grid(litres, units=units))),
                 rows)
    check_values(read_gas_file(write_text(tmp_path / "n.csv", cosmed_grid(rows, units=None))),
                 rows)
    stpd = [u if u != "mL/min" else "mL/min STPD" for u in UNITS]
    check_values(read_gas_file(write_text(tmp_path / "s.csv", cosmed_grid(rows, units=stpd))),
                 rows)


def test_cosmed_equal_rounded_times_are_accepted(tmp_path):
    rows = [(3.0, 1200.0, 1000.0), (4.0, 1200.0, 1000.0), (4.0, 1210.0, 1000.0),
            (6.0, 1200.0, 990.0), (9.0, 1200.0, 1000.0)]
    df = read_gas_file(write_text(tmp_path / "ties.csv", cosmed_grid(rows)))
    assert len(df) == 5


# --- malformed corpus: InputError in the library, exit code 2 on the command line ----------
GENERIC = "time_s,vo2_ml_per_min,vco2_ml_per_min\n"


def _corpus(tmp_path):
    """name -> (path, phrase the one-line message must contain)."""
    good = breaths(10)
    files = {}

    def text(name, content, phrase):
        p = tmp_path / name
        p.write_text(content)
        files[name] = (p, phrase)

    text("empty.csv", "", "file is empty")
    text("blank.csv", "\n\n  \n", "file is empty")
    text("header_only.csv", GENERIC, "no data rows")
    text("text_in_numbers.csv", GENERIC + "3,1200,1000\n6,12O0,1000\n", "text '12O0'")
    text("backwards.csv", GENERIC + "3,1200,1000\n9,1200,1000\n6,1200,1000\n", "goes backwards")
    text("repeated_time.csv", GENERIC + "3,1200,1000\n3,1200,1000\n", "repeats")
    text("wrong_units.csv", "time_s,vo2_ml_per_kg_per_min,vco2_ml_per_min\n3,18,15\n",
         "unsupported units")
    text("vo2_no_units.csv", "time_s,vo2,vco2\n3,1200,1000\n", "does not name its units")
    text("no_time.csv", "vo2_ml_per_min,vco2_ml_per_min\n1200,1000\n", "no time column")
    text("time_ms.csv", "time_ms,vo2_ml_per_min,vco2_ml_per_min\n3000,1200,1000\n",
         "no time column")
    text("no_vco2.csv", "time_s,vo2_ml_per_min\n3,1200\n", "no VCO2 column")
    text("negative.csv", GENERIC + "3,1200,1000\n6,-5,1000\n", "negative VO2 (-5 mL/min)")
    text("all_missing.csv", GENERIC + "3,,1000\n6,1200,\n", "no valid breaths")
    text("not_gas.csv", "a,b\n1,2\n", "no VO2 column")
    text("legacy.xls", "binary", ".xls")
    (tmp_path / "binary.csv").write_bytes(b"PK\x03\x04\x00\x00\xff\xfe,1\n")
    files["binary.csv"] = (tmp_path / "binary.csv", "not a text table")
    text("corrupt.xlsx", "this is not a zip file", "not a readable Excel workbook")
    no_vco2 = [h for h in HEADER if h != "VCO2"]
    units_no_vco2 = [u for h, u in zip(HEADER, UNITS, strict=True) if h != "VCO2"]
    files["cosmed_no_vco2.xlsx"] = (
        write_xlsx(tmp_path / "cosmed_no_vco2.xlsx",
                   cosmed_grid(good, header=no_vco2, units=units_no_vco2, time_cell=as_time)),
        "no VCO2 column")
    per_kg = [h if h != "VO2" else "VO2/Kg" for h in HEADER if h != "VO2/Kg"]
    files["cosmed_per_kg_only.xlsx"] = (
        write_xlsx(tmp_path / "cosmed_per_kg_only.xlsx",
                   cosmed_grid(good, header=per_kg, units=UNITS[:-1], time_cell=as_time)),
        "only 'VO2/Kg' (per kg) found")
    kg_units = [u if u != "mL/min" else "mL/kg/min" for u in UNITS]
    files["cosmed_units_per_kg.csv"] = (
        write_text(tmp_path / "cosmed_units_per_kg.csv", cosmed_grid(good, units=kg_units)),
        "per kg")
    hour_units = [u if u != "mL/min" else "mL/h" for u in UNITS]
    files["cosmed_units_mlh.csv"] = (
        write_text(tmp_path / "cosmed_units_mlh.csv", cosmed_grid(good, units=hour_units)),
        "unsupported VO2 units")
    files["cosmed_bad_time.csv"] = (
        write_text(tmp_path / "cosmed_bad_time.csv",
                   cosmed_grid(good, time_cell=lambda t: "late" if t > 20 else clock(t))),
        "'late'")
    files["cosmed_backwards.csv"] = (
        write_text(tmp_path / "cosmed_backwards.csv", cosmed_grid(good[:5] + good[2:4])),
        "goes backwards")
    files["cosmed_text_vo2.csv"] = (
        write_text(tmp_path / "cosmed_text_vo2.csv",
                   cosmed_grid(good, extra=lambda k: {"VO2": "ERR"} if k == 4 else {})),
        "text 'ERR' in numeric column VO2")
    files["cosmed_header_only.xlsx"] = (
        write_xlsx(tmp_path / "cosmed_header_only.xlsx", cosmed_grid([])), "no data rows")
    files["missing.csv"] = (tmp_path / "does_not_exist.csv", "no such file")
    return files


def test_malformed_corpus_raises_one_line_input_error(tmp_path):
    for name, (path, phrase) in _corpus(tmp_path).items():
        with pytest.raises(InputError) as info:
            read_gas_file(path)
        message = str(info.value)
        assert phrase in message, (name, message)
        assert str(path) in message and "\n" not in message, (name, message)


def test_malformed_corpus_exit_code_2_on_the_command_line(tmp_path, capsys):
    for name, (path, phrase) in _corpus(tmp_path).items():
        code = main(["metabolic", str(path), "--mass", "65", "--json", "--out",
                     str(tmp_path / "out")])
        captured = capsys.readouterr()
        err = captured.err.strip()
        assert code == 2, (name, err)
        assert err.startswith("hipexo: error:") and "\n" not in err, (name, err)
        assert phrase in err and str(path) in err, (name, err)
        assert captured.out == "", (name, captured.out)


def test_breaths_from_table_validates_dataframes():
    import pandas as pd

    from hipexo.io.gas import breaths_from_table

    df = pd.DataFrame({"time_s": [3.0, 6.0, 9.0], "vo2_l_per_min": [1.2, 1.2, None],
                       "vco2_l_per_min": [1.0, 1.0, 1.0]})
    out = breaths_from_table(df, source="trial 7")
    np.testing.assert_allclose(out["vo2_ml_per_s"], [20.0, 20.0])
    assert out.attrs["dropped_rows"] == 1
    df["vo2_l_per_min"] = ["1.2", "oops", "1.3"]
    with pytest.raises(InputError, match="trial 7: text 'oops'"):
        breaths_from_table(df, source="trial 7")
    with pytest.raises(InputError, match="trial 7: time not increasing"):
        breaths_from_table(df.assign(time_s=[3.0, 2.0, 9.0], vo2_l_per_min=1.2), source="trial 7")
