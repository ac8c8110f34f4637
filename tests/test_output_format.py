"""Terminal tables and the schedule CSV keep every digit a reader needs.

Each test fails on the old code: the summary table cut long values with "...", and the
schedule was written with %.17g (0.059999999999999998).
"""

import re

import numpy as np
import pandas as pd

from hipexo.commands.common import emit
from hipexo.study.protocol import read_schedule, study_schedule, write_schedule


def test_long_values_wrap_instead_of_being_cut(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "70")
    rates = {leg: {f"burst_{k}": 0.123456 + k for k in range(30)} for leg in ("r", "l")}
    path = "/a/very/long/folder/name/without/any/spaces/" + "x" * 90 + "/strides.csv"
    emit({"work_rate_w_per_kg": rates, "strides_csv": path}, False, "t")
    out = capsys.readouterr().out
    assert "..." not in out and "\u2026" not in out
    # every character of both values is printed, in order, across the wrapped lines
    flat = re.sub(r"[\s\u2502\u2503|]", "", out)
    assert path.replace(" ", "") in flat
    assert '"burst_29":29.123456' in flat.replace(" ", "")


def test_schedule_csv_writes_the_shortest_exact_floats(tmp_path):
    s = study_schedule(2, 0, 1.0)
    path = write_schedule(s, tmp_path / "schedule.csv")
    text = path.read_text()
    assert "0.059999999999999998" not in text and "0.12" in text
    assert not re.search(r"\d\.\d{15,}", text)  # no 17-significant-digit noise anywhere
    back = read_schedule(path)
    for col in ("magnitude_nm_per_kg", "end_timing_pct", "duration_s"):
        np.testing.assert_array_equal(back[col].to_numpy(float), s[col].to_numpy(float))
    assert isinstance(back, pd.DataFrame)
