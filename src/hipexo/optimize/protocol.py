"""The public participant-model protocol: any lab's model of its wearers, loaded from a file.

A participant model is a Python file that defines

    make_cohort(n, seed) -> [participant, ...]          # n objects, reproducible from seed

and every participant has

    mass_kg                                            # body mass, kg
    measure(profile, bout_s, rng) -> (net_w_per_kg, se_w_per_kg)
        # one bout of `bout_s` walked now (profile None = Power-Off): the session's estimate
        # of its steady net metabolic power and the SE the estimator reports; the participant
        # keeps its own clock and adaptation (it has walked the bout afterwards)
    true_net_w_per_kg(profile) -> float                # noise-free, at the present state
    optimum(bounds) -> profile                         # its true best profile now within bounds

Profiles are dicts with `onset_pct`, `peak_pct`, `end_pct` (% stride) and
`magnitude_nm_per_kg`; bounds are `{key: (lo, hi)}` over the same keys. The built-in families
(`FAMILIES`, files in `hipexo/optimize/families/`) are loaded by `load_participant_model`
exactly like a user's file, so nothing hipexo benchmarks itself on has a private door.

`ProtocolSource` is the measurement source of `hipexo.optimize.loop.run_session` for such a
participant; `score` rescores a recommended profile against the participant's own truth
(fraction of the achievable reduction), the way anyone can rescore a `--json` output.
Everything a user's file returns is checked: a missing function, an exception, NaN or a
wrong shape is one line (`InputError`) naming the file and what is wrong.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from hipexo.config import defaults as D
from hipexo.errors import InputError
from hipexo.optimize.loop import Measurement
from hipexo.optimize.space import FIELDS
from hipexo.optimize.transition import BoutEstimate

FAMILY_DIR = Path(__file__).with_name("families")
#: the built-in participant families (one file each in FAMILY_DIR), in the order of the tables
FAMILIES = ("landscape", "ding2018", "zhang2017", "slade2022", "franks2021", "paper", "misspecified",
            "selinger2015", "smith2006", "poggensee2021", "ingraham2022", "young2017",
            "ding2016")


def family_path(name: str) -> Path:
    return FAMILY_DIR / f"{name}.py"


@dataclass
class ParticipantModel:
    """A loaded participant-model file."""

    name: str
    path: Path
    module: ModuleType = field(repr=False)

    def _fail(self, what: str) -> InputError:
        return InputError(f"--participant-model {self.path}: {what}")

    def cohort(self, n: int, seed: int) -> list:
        """`make_cohort(n, seed)`, every participant checked for the protocol's attributes."""
        try:
            people = self.module.make_cohort(int(n), int(seed))
        except Exception as exc:  # noqa: BLE001 - a user's code: any failure is one line
            raise self._fail(f"make_cohort({n}, {seed}) raised {type(exc).__name__}: {exc}") from None
        try:
            people = list(people)
        except TypeError:
            raise self._fail(f"make_cohort({n}, {seed}) returned {type(people).__name__}, not a list") from None
        if len(people) != n:
            raise self._fail(f"make_cohort({n}, {seed}) returned {len(people)} participants, not {n}")
        lo, hi = D.PLAUSIBLE_BODY_MASS_KG
        for i, p in enumerate(people):
            for name in ("measure", "true_net_w_per_kg", "optimum"):
                if not callable(getattr(p, name, None)):
                    raise self._fail(f"participant {i} has no method {name}()")
            m = _number(getattr(p, "mass_kg", None))
            if m is None or not lo <= m <= hi:
                raise self._fail(f"participant {i} has mass_kg {getattr(p, 'mass_kg', None)!r}, "
                                 f"not a number in {lo:g}-{hi:g} kg")
        return people

    def call(self, i: int, what: str, fn, *args):
        try:
            return fn(*args)
        except InputError:
            raise
        except Exception as exc:  # noqa: BLE001 - a user's code: any failure is one line
            raise self._fail(f"participant {i}: {what} raised {type(exc).__name__}: {exc}") from None

    def true_net(self, i: int, p, profile: Mapping | None) -> float:
        v = _number(self.call(i, "true_net_w_per_kg()", p.true_net_w_per_kg, _copy(profile)))
        if v is None:
            raise self._fail(f"participant {i}: true_net_w_per_kg() returned a non-finite or non-number value")
        return v

    def optimum(self, i: int, p, bounds: Mapping[str, tuple[float, float]]) -> dict:
        got = self.call(i, "optimum()", p.optimum, {k: tuple(v) for k, v in bounds.items()})
        prof = _profile(got)
        if prof is None:
            raise self._fail(f"participant {i}: optimum() returned {got!r}; expected a dict of "
                             f"{', '.join(FIELDS)} with finite numbers")
        return prof


def _number(v) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if math.isfinite(f) else None


def _profile(v) -> dict | None:
    if not isinstance(v, Mapping):
        return None
    out = {}
    for k in FIELDS:
        f = _number(v.get(k))
        if f is None:
            return None
        out[k] = f
    return out


def _copy(profile: Mapping | None) -> dict | None:
    return None if profile is None else {k: float(profile[k]) for k in FIELDS}


def load_participant_model(spec: str | Path) -> ParticipantModel:
    """A built-in family by name (`FAMILIES`) or a user's FILE.py; InputError (one line) when
    the file is missing, does not import, or defines no `make_cohort`."""
    text = str(spec)
    path = family_path(text) if text in FAMILIES else Path(text)
    if path.suffix != ".py" or not path.is_file():
        raise InputError(f"--participant-model {text}: no such .py file (built-in families: {', '.join(FAMILIES)})")
    modname = "hipexo_participant_model_" + "".join(c if c.isalnum() else "_" for c in str(path.resolve()))
    try:
        loader_spec = importlib.util.spec_from_file_location(modname, path)
        module = importlib.util.module_from_spec(loader_spec)
        loader_spec.loader.exec_module(module)
    except Exception as exc:  # noqa: BLE001 - a user's file: any failure to import is one line
        raise InputError(f"--participant-model {path}: importing it raised {type(exc).__name__}: {exc}") from None
    if not callable(getattr(module, "make_cohort", None)):
        raise InputError(f"--participant-model {path}: defines no function make_cohort(n, seed)")
    return ParticipantModel(text if text in FAMILIES else path.stem, path, module)


def as_profile(desired) -> dict | None:
    """A ProfileParams (or None) as the protocol's profile dict."""
    return None if desired is None else {k: float(getattr(desired, k)) for k in FIELDS}


class ProtocolSource:
    """Bouts of a protocol participant for `run_session` (SIMULATED: a model, not a person).

    The rng of each bout is seeded by (seed, participant, evaluation), so a session is
    reproducible. The rows get the SIMULATED truth `true_change_pct` (the change at the
    state the bout was walked in, from `true_net_w_per_kg` before the bout) for the
    benchmark only; the optimiser never sees it."""

    simulated = True

    def __init__(self, model: ParticipantModel, index: int, participant, seed: int = 0) -> None:
        self.model, self.index, self.p, self.seed = model, int(index), participant, int(seed)
        self.t_s = 0.0

    def _change_pct(self, profile) -> float:
        off = self.model.true_net(self.index, self.p, None)
        return 100.0 * (self.model.true_net(self.index, self.p, profile) / off - 1.0) if off else math.nan

    def measure(self, desired, bout_s: float, index: int) -> Measurement:
        profile = as_profile(desired)
        truth = {"true_change_pct": self._change_pct(profile)}
        rng = np.random.default_rng([self.seed, self.index, int(index), 0x9A7])
        got = self.model.call(self.index, "measure()", self.p.measure, _copy(profile), float(bout_s), rng)
        vals = [_number(v) for v in got] if isinstance(got, Sequence) and not isinstance(got, str) else []
        if len(vals) != 2 or None in vals or vals[1] < 0.0:
            raise self.model._fail(f"participant {self.index}: measure() returned {got!r}; expected "
                                   "(net_w_per_kg, se_w_per_kg), two finite numbers, the SE >= 0")
        t0, self.t_s = self.t_s, self.t_s + float(bout_s)
        est = BoutEstimate(vals[0], vals[1], 0, t0, self.t_s)
        return Measurement(est, float(bout_s), desired, truth, {"t_s": self.t_s})

    def truth_of(self, desired) -> dict:
        """SIMULATED: the true change of `desired` now (the participant's present state)."""
        return {"true_change_now_pct": self._change_pct(as_profile(desired))}

    def restore(self, state: dict) -> None:
        raise InputError("--resume: a --participant-model session cannot be resumed (the model's "
                         "state lives in its own objects)")


def score(model: ParticipantModel, index: int, participant, recommended: Mapping,
          bounds: Mapping[str, tuple[float, float]]) -> dict:
    """Rescore `recommended` on the participant's truth now: the fraction of the achievable
    reduction (Power-Off minus recommended over Power-Off minus the optimum within `bounds`)."""
    off = model.true_net(index, participant, None)
    rec = model.true_net(index, participant, recommended)
    best_profile = model.optimum(index, participant, bounds)
    best = model.true_net(index, participant, best_profile)
    gain = off - best
    return {
        "power_off_net_w_per_kg": off, "recommended_net_w_per_kg": rec, "optimum": best_profile,
        "optimum_net_w_per_kg": best,
        "achievable_change_pct": 100.0 * (best / off - 1.0),
        "recommended_change_pct": 100.0 * (rec / off - 1.0),
        "fraction_of_achievable": (off - rec) / gain if gain > 0 else math.nan,
    }
