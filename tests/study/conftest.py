"""A small virtual study (2 participants, --time-scale 0.1) that several study tests compare
against: run once per test process, locally on the process pool."""

import pytest
from study_tables import SMALL

from hipexo.study.runner import StudyOptions, run_study


@pytest.fixture(scope="session")
def reference_study(tmp_path_factory):
    """(OUT, summary) of the small study run locally with the default (h5) recordings."""
    out = tmp_path_factory.mktemp("reference") / "study"
    summary = run_study(out, StudyOptions(**SMALL, progress=False))
    return out, summary
