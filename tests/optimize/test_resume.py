"""Resume: a session stopped after some bouts and continued proposes exactly what an
uninterrupted run with the same seed proposes."""

import numpy as np
import pytest

from hipexo.optimize import make_optimizer, store
from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.loop import LoopConfig, run_session
from hipexo.optimize.space import Space
from hipexo.optimize.virtual import VirtualSource
from hipexo.twin.landscape import make_landscape_cohort


def session(name, budget_s, rows=None, folder=None):
    p = make_landscape_cohort(3, 0)[1]
    space = Space.build(["peak", "end", "mag"])
    cfg = LoopConfig(budget_s=budget_s, policy=BoutPolicy(bout_s=60.0), baseline_s=60.0)
    opt = make_optimizer(name, space, 7, **({"n_initial": 3} if name == "bo" else {}))
    on_row = None
    if folder is not None:
        def on_row(rs):
            store.write_rows(folder, rs, simulated=True)
    return run_session(space, opt, VirtualSource(p, 7), cfg, rows, on_row=on_row)[0]


@pytest.mark.parametrize("name", ["cma", "bo", "random"])
def test_resumed_session_continues_exactly(tmp_path, name):
    full = session(name, 11 * 60.0)
    part = session(name, 6 * 60.0, folder=tmp_path)  # stops early (its last bout: "final")
    stored = store.read_rows(tmp_path)
    assert len(stored) == len(part)
    # drop the stopped run's closing re-measurement, as an interrupted run would not have it
    stored = [r for r in stored if r["kind"] != "final"]
    resumed = session(name, 11 * 60.0, rows=stored)
    k = len(stored)
    assert resumed[k]["kind"] == full[k]["kind"]
    np.testing.assert_allclose(resumed[k]["x"], full[k]["x"], rtol=0, atol=1e-12)
    # and the breaths, hence the estimates, of the continued bouts are the same too
    assert resumed[k]["estimated_change_pct"] == pytest.approx(full[k]["estimated_change_pct"], abs=1e-9)
    assert resumed[-1]["walking_min"] == pytest.approx(full[-1]["walking_min"])
