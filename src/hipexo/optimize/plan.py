"""A session's plan: its settings -> (space, loop configuration, optimiser), and its participant.

Shared by the virtual and the live mode of `hipexo optimize` and by `--resume`
(`hipexo.optimize.session` runs them). The prior is resolved once (`resolve_prior`) and stored
in session.json, so a resumed session replays with the same one.
"""

from __future__ import annotations

from hipexo.config import defaults as D
from hipexo.errors import InputError
from hipexo.optimize import make_optimizer
from hipexo.optimize.baselines import grid_space
from hipexo.optimize.bouts import BoutPolicy
from hipexo.optimize.drift import DriftModel
from hipexo.optimize.loop import LoopConfig
from hipexo.optimize.prior import prior_from_sessions, simulated_prior
from hipexo.optimize.space import Space, device_ceiling_nm_per_kg, parse_bounds, parse_params
from hipexo.twin.landscape import make_landscape_cohort

PRIOR_CHOICES = ("off", "simulated", "on")  # "on": the earlier spelling of "simulated"


def participant(name: str, cohort_seed: int):
    """Landscape participant `P03` (or `3`) of the virtual cohort (SIMULATED)."""
    text = name.strip().upper().removeprefix("P")
    try:
        k = int(text)
    except ValueError:
        raise InputError(f"--participant must look like P03 or 3, got {name!r}") from None
    if k < 1:
        raise InputError(f"--participant must be 1 or more, got {name!r}")
    return make_landscape_cohort(max(D.COHORT_N, k), cohort_seed)[k - 1]


def resolve_prior(choice: str | None, prior_from) -> dict | None:
    """The prior of `--prior` / `--prior-from` (with its provenance), None without either."""
    if prior_from:
        return prior_from_sessions(prior_from)
    if choice in ("simulated", "on"):
        return simulated_prior()
    return None


def session_plan(s: dict, mass_kg: float):
    """(space, loop config, optimiser) of a session's settings `s` for a wearer of `mass_kg`:
    the magnitude ceiling is the device's (the controller's fuse rule over the mass) or a lower
    `--mag-max`."""
    ceiling = device_ceiling_nm_per_kg(mass_kg)
    if s["mag_max"] is not None:
        if s["mag_max"] > ceiling + 1e-12:
            raise InputError(f"--mag-max {s['mag_max']:g} Nm/kg is above the device ceiling {ceiling:.3g} Nm/kg")
        ceiling = s["mag_max"]
    fixed = {k: v for k, v in s["fixed"].items() if v is not None}
    space = Space.build(parse_params(s["params"]), parse_bounds(s["bounds"]), fixed, mag_ceiling_nm_per_kg=ceiling)
    space = grid_space(space) if s["optimizer"] == "grid" else space
    cfg = LoopConfig(budget_s=s["budget_s"], policy=BoutPolicy(s["bout_policy"], s["bout_s"]),
                     baseline_s=s["baseline_s"], adaptation=s["adaptation"],
                     remeasure_every=s.get("remeasure_every", D.OPTIMIZE_REMEASURE_EVERY),
                     drift_model=DriftModel(prior_assisted_s=s.get("assisted_before_s", 0.0)))
    prior = s.get("prior_resolved")
    if prior is None and s.get("prior") in ("simulated", "on"):  # a folder from before the prior was stored
        prior = resolve_prior(s["prior"], None)
    opt = make_optimizer(s["optimizer"], space, s["seed"], prior=prior, adaptation=s["adaptation"])
    return space, cfg, opt
