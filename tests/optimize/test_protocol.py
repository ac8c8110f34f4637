"""The public participant-model protocol: loading (one-line errors), rescoring, the families'
published constants, and `--cohort --participant-model --json` against a hand-made model."""

import json
import math
import textwrap

import numpy as np
import pytest

from hipexo.cli import main
from hipexo.config import defaults as D
from hipexo.errors import InputError
from hipexo.optimize.protocol import FAMILIES, family_path, load_participant_model, score

from ._scripts import load_script

# a participant model written here, not by the families: cost is an exact quadratic bowl
# around a per-person optimum, so the fraction of any profile is known by hand
BOWL = '''
import numpy as np
KEYS = ("onset_pct", "peak_pct", "end_pct", "magnitude_nm_per_kg")
SCALE = {"onset_pct": 30.0, "peak_pct": 30.0, "end_pct": 34.0, "magnitude_nm_per_kg": 0.3}

class Person:
    def __init__(self, i):
        self.mass_kg = 60.0 + 5 * i
        self.best = {"onset_pct": 85.0, "peak_pct": 20.0 + i, "end_pct": 50.0 - i, "magnitude_nm_per_kg": 0.2}
        self.walked = 0.0

    def change(self, p):
        if p is None:
            return 0.0
        q = sum(((p[k] - self.best[k]) / SCALE[k]) ** 2 for k in KEYS)
        return -20.0 + 80.0 * q  # % vs Power-Off

    def true_net_w_per_kg(self, p):
        return 3.0 * (1.0 + self.change(p) / 100.0)

    def measure(self, p, bout_s, rng):
        self.walked += bout_s
        return self.true_net_w_per_kg(p) + 0.03 * rng.standard_normal(), 0.03

    def optimum(self, bounds):
        return {k: float(np.clip(self.best[k], *bounds[k])) for k in KEYS}

def make_cohort(n, seed):
    return [Person(i) for i in range(n)]
'''


def write(tmp_path, text, name="model.py"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_score_is_the_fraction_of_the_achievable_reduction_by_hand(tmp_path):
    model = load_participant_model(write(tmp_path, BOWL))
    p = model.cohort(2, 0)[1]
    bounds = {k: tuple(v) for k, v in D.OPTIMIZE_BOUNDS.items()}
    rec = {"onset_pct": 85.0, "peak_pct": 21.0, "end_pct": 49.0 + 3.4, "magnitude_nm_per_kg": 0.2}
    sc = score(model, 1, p, rec, bounds)
    # Power-Off 3.0, optimum -20 %, recommended -20 + 80 (0.1)^2 = -19.2 %: fraction 19.2 / 20
    assert sc["fraction_of_achievable"] == pytest.approx(19.2 / 20.0, rel=1e-12)
    assert sc["achievable_change_pct"] == pytest.approx(-20.0)


def test_cohort_benchmark_json_has_the_issue_keys_and_rescores_from_recommended(tmp_path, capsys):
    path = write(tmp_path, BOWL)
    code = main(["optimize", "--cohort", "2", "--seeds", "1", "--participant-model", str(path),
                 "--optimizer", "cma,tpe", "--workers", "1", "--out", str(tmp_path / "o"), "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    res = json.loads(out.out)
    assert {"default_optimizer", "cohort_seed", "bounds", "runs"} <= set(res)
    assert res["default_optimizer"] == D.OPTIMIZE_DEFAULT_OPTIMIZER and res["cohort_seed"] == 0
    assert len(res["runs"]) == 2 * 1 * 2
    model = load_participant_model(path)
    for run in res["runs"]:
        assert {"participant", "seed", "optimizer", "recommended", "assisted_walking_s"} <= set(run)
        assert run["assisted_walking_s"] == pytest.approx(60.0 * 30.0 - D.OPTIMIZE_BASELINE_S)  # all but Power-Off
        # rescoring the recommended profile with the model's own truth gives the reported fraction
        # (a fresh cohort: the bowl has no adaptation, so "now" is any time)
        p = model.cohort(2, 0)[run["participant"]]
        bounds = {k: tuple(v) for k, v in res["bounds"].items()}
        assert score(model, run["participant"], p, run["recommended"], bounds)["fraction_of_achievable"] == \
            pytest.approx(run["fraction_of_achievable"], rel=1e-9)
        assert run["fraction_of_achievable"] > 0.3  # a bowl with 1 % noise: every run finds much of it


@pytest.mark.parametrize(("text", "message"), [
    ("x = 1\n", "defines no function make_cohort"),
    ("def make_cohort(n, seed):\n    raise RuntimeError('boom')\n", "make_cohort(1, 0) raised RuntimeError: boom"),
    ("def make_cohort(n, seed):\n    return []\n", "returned 0 participants, not 1"),
    ("import nosuchmodule_xyz\n", "importing it raised ModuleNotFoundError"),
    (BOWL.replace("self.mass_kg = 60.0 + 5 * i", "self.mass_kg = float('nan')"), "mass_kg nan"),
    (BOWL.replace("    def optimum(self, bounds):", "    def _optimum(self, bounds):"), "has no method optimum()"),
    (BOWL.replace("return self.true_net_w_per_kg(p) + 0.03 * rng.standard_normal(), 0.03",
                  "return float('nan'), 0.03"), "measure() returned (nan, 0.03)"),
    (BOWL.replace("return self.true_net_w_per_kg(p) + 0.03 * rng.standard_normal(), 0.03",
                  "return [1.0, 2.0, 3.0]"), "expected (net_w_per_kg, se_w_per_kg)"),
    (BOWL.replace("return {k: float(np.clip(self.best[k], *bounds[k])) for k in KEYS}",
                  "return {'onset_pct': 1.0}"), "optimum() returned"),
    (BOWL.replace("return 3.0 * (1.0 + self.change(p) / 100.0)", "return 1 / 0"),
     "true_net_w_per_kg() raised ZeroDivisionError"),
])
def test_a_broken_model_file_is_one_line_naming_the_file(tmp_path, capsys, text, message):
    path = write(tmp_path, text, "lab_model.py")
    code = main(["optimize", "--cohort", "1", "--participant-model", str(path), "--optimizer", "random",
                 "--workers", "1", "--budget-min", "5", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err and message in err


def test_missing_file_and_a_model_outside_a_benchmark(tmp_path, capsys):
    assert main(["optimize", "--cohort", "1", "--participant-model", str(tmp_path / "none.py")]) == 2
    assert "no such .py file" in capsys.readouterr().err
    assert main(["optimize", "--participant-model", "ding2018", "--out", str(tmp_path)]) == 2
    assert "give --cohort N" in capsys.readouterr().err


def test_built_in_families_load_through_the_users_loader():
    for name in FAMILIES:
        m = load_participant_model(name)
        assert m.path == family_path(name) and m.module.__name__.startswith("hipexo_participant_model_")
        by_path = load_participant_model(str(m.path))  # the same file through a user's spelling
        assert by_path.module.__name__ == m.module.__name__
        p = m.cohort(2, 3)[0]
        net, se = p.measure(None, 120.0, np.random.default_rng(0))
        assert math.isfinite(net) and se >= 0.0
    with pytest.raises(InputError, match="no such .py file"):
        load_participant_model("ding2019")


@pytest.mark.parametrize(("family", "attr", "mean", "sd"), [
    ("ding2018", "depth", 17.4, 3.2 * math.sqrt(8.0)),  # Ding 2018: 17.4 +- 3.2 % (SEM, n = 8)
    ("zhang2017", "depth", 24.2, 7.4),  # Zhang 2017: 24.2 +- 7.4 %
    ("slade2022", "depth", 23.0, 8.0),  # Slade 2022: 23 +- 8 %
    ("franks2021", "depth", 26.0, 8.0),  # Franks 2021: 26 %
])
def test_families_draw_the_published_benefit(family, attr, mean, sd):
    people = load_participant_model(family).cohort(4000, 11)
    v = np.array([getattr(p, attr) for p in people])
    # 4000 draws: the mean within 4 SE, the SD within 6 %
    assert v.mean() == pytest.approx(mean, abs=4 * sd / math.sqrt(v.size))
    assert v.std(ddof=1) == pytest.approx(sd, rel=0.06)


def test_zhang2017_optima_spread_as_published():
    people = load_participant_model("zhang2017").cohort(4000, 5)
    for key, sd in (("onset_pct", 6.7), ("peak_pct", 2.3), ("end_pct", 2.0)):
        assert np.std([p.opt[key] for p in people], ddof=1) == pytest.approx(sd, rel=0.06)


def test_published_bout_error_law_by_hand():
    from hipexo.optimize.families._shared import published_error_sd

    k = math.sqrt(math.pi / 2.0)
    for minutes, mae in D.BOUT_ERROR_TABLE_PCT.items():
        assert published_error_sd(60.0 * minutes) == pytest.approx(mae / 100.0 * k, rel=1e-12)
    # halfway (log-log) between 2 and 3 min: the geometric mean of 4.5 % and 2 %
    assert published_error_sd(60.0 * math.sqrt(6.0)) == pytest.approx(math.sqrt(4.5 * 2.0) / 100.0 * k, rel=1e-12)
    assert published_error_sd(600.0) == pytest.approx(1.0 / 100.0 * k)  # held at its end


def test_family_optimum_is_a_minimum_of_its_own_truth():
    bounds = {k: tuple(v) for k, v in D.OPTIMIZE_BOUNDS.items()}
    rng = np.random.default_rng(2)
    for name in FAMILIES[1:]:
        p = load_participant_model(name).cohort(1, 4)[0]
        best = p.optimum(bounds)
        v = p.true_net_w_per_kg(best)
        for _ in range(200):  # no random feasible profile of the box is better
            x = {k: rng.uniform(*bounds[k]) for k in bounds}
            if (x["peak_pct"] - x["onset_pct"]) % 100 < 4 or (x["end_pct"] - x["peak_pct"]) % 100 < 4:
                continue
            assert p.true_net_w_per_kg(x) >= v - 1e-9, (name, x)


def test_a_held_out_familys_json_rescored_outside_hipexo_gives_the_reported_fractions(tmp_path, capsys):
    """`scripts/optimize_rescore.py` loads the model with importlib and scores the recommended
    profiles with none of hipexo's code: its fractions equal the reported ones, and each run's
    box has the magnitude capped by hand at the fuse rule, ((300 - 30) N x 0.10 m - 3 Nm/rad x
    (0.70 + 20 deg) rad) / mass = 23.8528 Nm / mass (the third wearer, 88.1 kg, below 0.30)."""
    rescore = load_script("optimize_rescore")
    model = str(family_path("ding2016"))
    code = main(["optimize", "--cohort", "3", "--seeds", "1", "--participant-model", model, "--budget-min", "10",
                 "--workers", "1", "--out", str(tmp_path / "o"), "--json"])
    out = capsys.readouterr()
    assert code == 0, out.err
    res = json.loads(out.out)
    masses = [p.mass_kg for p in rescore.load(model).make_cohort(3, 0)]
    ceiling_nm = 270.0 * 0.10 - 3.0 * (0.70 + math.radians(20.0))
    for run in res["runs"]:
        assert run["bounds"]["magnitude_nm_per_kg"][1] == pytest.approx(min(0.30, ceiling_nm / masses[run["participant"]]), rel=1e-12)
    assert res["runs"][2]["bounds"]["magnitude_nm_per_kg"][1] < 0.30
    rows = rescore.rescore(model, res)
    assert len(rows) == 3
    for r in rows:
        assert r["fraction"] == pytest.approx(r["reported"], rel=1e-12, abs=1e-12)
