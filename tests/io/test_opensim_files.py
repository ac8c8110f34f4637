"""OpenSim .mot/.sto/.trc: round trip, and agreement with OpenSim's own readers and writers."""

import numpy as np
import opensim as osim
import pytest

from hipexo.errors import InputError
from hipexo.io.opensim_files import read_table, write_table, write_trc


def test_round_trip_keeps_values_header_and_degrees(tmp_path):
    t = np.arange(0, 1, 0.01)
    data = np.column_stack([t, np.sin(t) * 1e3, np.exp(-t) * 1e-4])
    path = write_table(tmp_path / "q.mot", ["time", "hip_flexion_r", "small"], data, in_degrees=True)
    table = read_table(path)
    assert table.columns == ["time", "hip_flexion_r", "small"]
    assert table.in_degrees is True
    assert table.header["nRows"] == "100" and table.name == "q"
    np.testing.assert_allclose(table.data, data, rtol=1e-11, atol=0)


def test_opensim_reads_our_file_and_we_read_opensims(tmp_path):
    t = np.linspace(0, 0.5, 51)
    data = np.column_stack([t, 3 * t, -t**2])
    ours = write_table(tmp_path / "ours.sto", ["time", "a", "b"], data)
    table = osim.TimeSeriesTable(str(ours))  # OpenSim's STO reader, independent of ours
    assert list(table.getColumnLabels()) == ["a", "b"]
    np.testing.assert_allclose(table.getMatrix().to_numpy(), data[:, 1:], rtol=1e-11)
    # OpenSim 4 writes no name line and no nRows/nColumns.
    theirs = osim.TimeSeriesTable()
    theirs.setColumnLabels(["x", "y"])
    for row in data:
        theirs.appendRow(float(row[0]), osim.RowVector([float(row[1]), float(row[2])]))
    theirs.addTableMetaDataString("inDegrees", "no")
    osim.STOFileAdapter.write(theirs, str(tmp_path / "theirs.sto"))
    back = read_table(tmp_path / "theirs.sto")
    assert back.columns == ["time", "x", "y"] and back.in_degrees is False
    np.testing.assert_allclose(back.data, data, rtol=1e-12)


def test_simm_style_header(tmp_path):
    path = tmp_path / "old.mot"
    path.write_text("name old.mot\ndatacolumns 2\ndatarows 3\nrange 0 0.2\nendheader\n"
                    "time   ground_force_vy\n0 1\n0.1 2\n0.2 3\n")
    table = read_table(path)
    assert table.name == "old.mot"
    np.testing.assert_array_equal(table.column("ground_force_vy"), [1, 2, 3])


@pytest.mark.parametrize(
    "text, message",
    [
        ("version=1\ntime\ta\n0\t1\n", "endheader"),
        ("nRows=3\nendheader\ntime\ta\n0\t1\n0.1\t2\n", "header says 3 rows"),
        ("nColumns=3\nendheader\ntime\ta\n0\t1\n", "header says 3 columns"),
        ("endheader\ntime\ta\tb\n0\t1\t2\n0.1\t2\n", "row 2 has 2 values"),
        ("endheader\ntime\ta\n0\t1\t5\n", "row 1 has 3 values"),
        ("endheader\ntime\ta\n0\tabc\n", "malformed data rows"),
        ("endheader\nframe\ta\n0\t1\n", "first column must be 'time'"),
        ("endheader\ntime\ta\n", "no data rows"),
        ("endheader\ntime\ta\ta\n0\t1\t2\n", "duplicate"),
        ("nRows=x\nendheader\ntime\ta\n0\t1\n", "not an integer"),
    ],
)
def test_malformed_files_raise_one_line(tmp_path, text, message):
    path = tmp_path / "bad.sto"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as err:
        read_table(path)
    assert "\n" not in str(err.value) and "bad.sto" in str(err.value)


def test_missing_column_and_missing_file(tmp_path):
    path = write_table(tmp_path / "a.sto", ["time", "a"], np.zeros((2, 2)))
    with pytest.raises(InputError, match="no column 'b'"):
        read_table(path).column("b")
    with pytest.raises(InputError, match="no such file|cannot read"):
        read_table(tmp_path / "nope.sto")


def test_trc_is_read_by_opensim(tmp_path):
    t = np.arange(0, 0.2, 0.01)
    xyz = np.random.default_rng(0).normal(size=(len(t), 2, 3))
    xyz[3, 1] = np.nan  # a gap
    path = write_trc(tmp_path / "m.trc", t, ["A", "B"], xyz, units="mm")
    table = osim.TimeSeriesTableVec3(str(path))  # OpenSim's TRC reader
    assert list(table.getColumnLabels()) == ["A", "B"]
    assert table.getTableMetaDataAsString("Units") == "mm"
    got = np.array([[list(table.getRowAtIndex(i)[j].to_numpy()) for j in range(2)] for i in range(len(t))])
    np.testing.assert_allclose(got, xyz, rtol=1e-9)
    np.testing.assert_allclose(np.array(table.getIndependentColumn()), t, atol=1e-12)
