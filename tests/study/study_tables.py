"""Comparing the tables of two study runs (the small study of tests/study/conftest.py)."""

from pathlib import Path

import numpy as np
import pandas as pd

SMALL = {"n_participants": 2, "time_scale": 0.1}
TABLES = ("trials.parquet", "conditions.parquet", "curves.parquet", "models.csv",
          "paired_tests.csv")


def read_tables(out: Path) -> dict[str, pd.DataFrame]:
    return {name: (pd.read_parquet if name.endswith(".parquet") else pd.read_csv)(Path(out) / name)
            for name in TABLES}


def assert_same_tables(a: Path, b: Path, rtol: float = 0.0) -> None:
    """Every table of study `a` equals study `b`'s (exactly with rtol 0)."""
    ta, tb = read_tables(a), read_tables(b)
    for name in TABLES:
        x, y = ta[name], tb[name]
        assert list(x.columns) == list(y.columns) and x.shape == y.shape, name
        for col in x.columns:
            if x[col].dtype.kind in "fc":
                np.testing.assert_allclose(x[col], y[col], rtol=rtol, atol=0, equal_nan=True,
                                           err_msg=f"{name}:{col}")
            elif x[col].dtype == object and len(x) and isinstance(x[col].iloc[0], np.ndarray):
                for u, v in zip(x[col], y[col], strict=True):
                    np.testing.assert_allclose(u, v, rtol=rtol, atol=0, err_msg=f"{name}:{col}")
            else:
                assert x[col].tolist() == y[col].tolist(), f"{name}:{col}"


#: Tables of the small study (`SMALL`, seed 0, default h5 recordings) stored from the code
#: before the speed work of issue 14 (main at 2768332): the study's numbers must not move.
#: Regenerate only for a deliberate change of the numbers (twin, analysis or statistics):
#: ``hipexo study --participants 2 --time-scale 0.1 --out OUT`` and copy OUT's `TABLES` and
#: elimination.csv here.
REFERENCE = Path(__file__).parent / "reference_small"
