"""The small study's tables equal those stored from the code before the speed work (issue
14: parallel tail, fits reused, cached filter designs, faster recordings), to 1e-9."""

import numpy as np
import pandas as pd
from study_tables import REFERENCE, assert_same_tables


def test_the_small_study_reproduces_the_stored_reference_tables(reference_study):
    out, _ = reference_study
    assert_same_tables(REFERENCE, out, rtol=1e-9)
    a = pd.read_csv(REFERENCE / "elimination.csv")
    b = pd.read_csv(out / "elimination.csv")
    assert list(a.columns) == list(b.columns) and a.shape == b.shape
    for col in a.columns:
        if a[col].dtype.kind == "f":
            np.testing.assert_allclose(b[col], a[col], rtol=1e-9, atol=0, equal_nan=True)
        else:
            assert a[col].tolist() == b[col].tolist(), col
