"""The defaults of `hipexo optimize` are the leave-one-family-out choice, and on a reduced
cohort of families they beat the planted defaults of issue 11 (the SIMULATED prior and the
drift law fitted on hipexo's own landscape)."""

import re
from pathlib import Path

import numpy as np

from hipexo.config import defaults as D
from hipexo.optimize.benchmark import Task, run_task
from hipexo.optimize.protocol import FAMILIES, load_participant_model

from ._scripts import load_script

ROOT = Path(__file__).resolve().parents[2]


def _lofo_script():
    return load_script("optimize_lofo")


def test_defaults_are_the_configuration_the_published_selection_picked():
    """docs/optimize.md names the configuration the maximin rule picked on all families; every
    field of it is what defaults.py and the optimiser classes use when nothing is given."""
    doc = (ROOT / "docs" / "optimize.md").read_text()
    m = re.search(r"The rule on all \d+ selecting families picks \*\*(.+?)\*\*, the default\.", doc)
    assert m, "the leave-one-family-out table is missing from docs/optimize.md"
    chosen = _lofo_script().CANDIDATES[m.group(1)]
    task = Task(0, 0, D.OPTIMIZE_DEFAULT_OPTIMIZER, 1800.0)  # every field at its default
    assert chosen["optimizer"] == task.optimizer == D.OPTIMIZE_DEFAULT_OPTIMIZER
    assert chosen["adaptation"] == task.adaptation == D.OPTIMIZE_ADAPTATION
    assert chosen["bout_s"] == task.bout_s == D.OPTIMIZE_BOUT_S
    assert chosen.get("remeasure_every", D.OPTIMIZE_REMEASURE_EVERY) == task.remeasure_every
    assert chosen.get("params", ("onset", "peak", "end", "mag")) == task.params
    opts = chosen.get("extra", {}).get(chosen["optimizer"], {})
    if chosen["optimizer"] == "cma":
        assert opts["incumbent"] == D.OPTIMIZE_CMA_INCUMBENT and opts["mirrors"] == D.OPTIMIZE_CMA_MIRRORS
        assert opts["popsize"] is None and opts["cma_options"] == {}
        assert opts.get("start", "centre") == D.OPTIMIZE_CMA_START
        assert opts.get("sigma0", D.OPTIMIZE_CMA_SIGMA0) == D.OPTIMIZE_CMA_SIGMA0
    assert task.prior is None  # a prior is never a default


ISSUE11 = dict(optimizer="cma", adaptation="drift", bout_s=120.0, prior=True,
               extra={"cma": {"incumbent": "best", "mirrors": "none"}})


def _median(model, **kw):
    runs = [run_task(Task(i, 0, budget_s=1800.0, n_participants=5, cohort_seed=3, model=model, **kw))
            for i in range(5)]
    return float(np.median([r["fraction_of_achievable"] for r in runs]))


def test_default_beats_the_planted_defaults_where_their_constants_are_wrong():
    """zhang2017's optima lie near 50 % end timing with a sharp drop on the late side (Malcolm
    2013's sweep); the SIMULATED prior sits near 59 % and starts CMA-ES there with a small
    step (issue 24's diagnosis). On five participants of another cohort seed than the
    table's, the defaults reach most of the achievable reduction and far more than issue
    11's planted defaults; a default with the prior or the drift law back fails this."""
    default = _median("zhang2017", optimizer=D.OPTIMIZE_DEFAULT_OPTIMIZER)
    planted = _median("zhang2017", **ISSUE11)
    assert default > 0.6, default
    assert default > planted + 0.2, (default, planted)


def test_the_held_out_families_choose_nothing():
    """Every family file that says HELD_OUT is out of the selection, and only those."""
    lofo = _lofo_script()
    marked = {f for f in FAMILIES if getattr(load_participant_model(f).module, "HELD_OUT", False)}
    assert marked == set(lofo.HELD_OUT) == {"poggensee2021", "ingraham2022", "young2017", "ding2016"}
    assert set(lofo.SELECTING) == set(FAMILIES) - marked
