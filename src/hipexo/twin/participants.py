"""Virtual participants: a seeded cohort and their metabolic response models (SIMULATED).

**Cohort.** Height and body mass are drawn from the paper's cohort (65.3 +- 13.1 kg,
1.66 +- 0.08 m; correlation 0.6, choice). For three or more participants the draws are
standardised so that the cohort's sample mean, SD and correlation equal the paper's exactly
(the virtual cohort then has the paper's anthropometrics, not a random deviation from them). Each
participant also gets a standing-rest metabolic rate (~1.4 W/kg) and a No-Exo net walking
cost (~2.7 W/kg), log-normal with a 10 % CV, a Power-Off penalty and a random intercept.

**Metabolic response** (steady-state net metabolic power, W/kg, of one trial), driven by what
the twin *delivered* in that trial:

- ``landscape`` (default): a personal landscape over the four profile parameters with an
  efficiency cap and a training state, `hipexo.twin.landscape` (the state is walked through
  the session by `hipexo.study.virtual.session_breaths`).
- ``empirical``: the paper's fitted surface. No-Exo: N. Power-Off: PO = N (1 + penalty),
  penalty +15.6 % (No-Exo 4.8 % below the best condition, which is 9.1 % below Power-Off).
  Powered: PO (1 + (c Mag Tim + u_i) / 100), c = -1.68 %/(Nm/kg %), Mag and Tim the delivered
  peak magnitude (Nm/kg) and end timing (% stride), u_i the participant's random intercept.
- ``joint-work``: a joint-space model. Power-Off: N (1 + 0.01 x 5.77 kg) (1 %/kg of added
  mass, Browning 2007). Powered: PO minus the metabolic cost of the biological hip work the
  exoskeleton replaced, (W+_0 - W+) / 0.25 + (|W-_0| - |W-|) / 1.20 per second (muscle
  efficiencies of positive and negative work, Margaria 1968), where W+/W- are the positive
  and negative biological hip work rates with the exo torque and W+_0, W-_0 without it; plus
  the participant's random intercept as a percentage of PO.

Every trial adds a trial-to-trial noise (5 % SD) to the steady state; the breath-by-breath
generator (`hipexo.twin.breath`) then adds breath noise and drift.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hipexo.config.defaults import (
    ADDED_MASS_COST_PER_KG,
    COHORT_HEIGHT_M,
    COHORT_MASS_KG,
    EMPIRICAL_MAG_TIM_PCT,
    EXO_MASS_KG,
    HEIGHT_MASS_CORRELATION,
    MUSCLE_EFFICIENCY_NEGATIVE,
    MUSCLE_EFFICIENCY_POSITIVE,
    NET_WALKING_W_PER_KG,
    PARTICIPANT_INTERCEPT_SD_PCT,
    PARTICIPANT_METABOLIC_CV,
    POWER_OFF_PENALTY,
    REST_METABOLIC_W_PER_KG,
    TRIAL_NOISE_SD_PCT,
)
from hipexo.errors import InputError

MODELS = ("landscape", "empirical", "joint-work")
DEFAULT_MODEL = "landscape"  # hipexo.twin.landscape; its state is walked in study.virtual
KINDS = ("powered", "power_off", "no_exo")


@dataclass(frozen=True)
class VirtualParticipant:
    """One simulated participant (all fields SIMULATED)."""

    participant: str
    index: int
    body_mass_kg: float
    height_m: float
    rest_w_per_kg: float
    net_walking_w_per_kg: float  # No-Exo net walking cost
    power_off_penalty: float  # fraction over No-Exo (empirical model)
    intercept_pct: float  # random intercept of the change vs Power-Off, %
    seed: int

    def as_dict(self) -> dict:
        return {**asdict(self), "simulated": True}


def _standardised(z: np.ndarray) -> np.ndarray:
    return (z - z.mean()) / z.std(ddof=1) if z.size >= 3 else z


def make_cohort(n: int, seed: int = 0) -> list[VirtualParticipant]:
    """`n` virtual participants P01..Pn, reproducible from `seed`.

    Example
    -------
    >>> c = make_cohort(10, seed=0)
    >>> round(float(np.mean([p.body_mass_kg for p in c])), 1), len(c)
    (65.3, 10)
    """
    if n < 1:
        raise InputError(f"need at least one participant, got {n}")
    rng = np.random.default_rng([int(seed), 0xC0407])
    z_h = _standardised(rng.standard_normal(n))
    z_o = rng.standard_normal(n)
    rho = HEIGHT_MASS_CORRELATION
    if n >= 3:  # exact sample correlation rho: combine z_h with a standardised orthogonal part
        zc = z_h - z_h.mean()
        z_o = z_o - z_o.mean()
        z_o = _standardised(z_o - (z_o @ zc) / (zc @ zc) * zc)
    z_m = rho * z_h + np.sqrt(1.0 - rho**2) * z_o
    height = COHORT_HEIGHT_M[0] + COHORT_HEIGHT_M[1] * z_h
    mass = COHORT_MASS_KG[0] + COHORT_MASS_KG[1] * z_m
    sigma = np.sqrt(np.log1p(PARTICIPANT_METABOLIC_CV**2))
    rest = REST_METABOLIC_W_PER_KG * rng.lognormal(-0.5 * sigma**2, sigma, n)
    walk = NET_WALKING_W_PER_KG * rng.lognormal(-0.5 * sigma**2, sigma, n)
    intercept = rng.normal(0.0, PARTICIPANT_INTERCEPT_SD_PCT, n)
    return [
        VirtualParticipant(
            participant=f"P{i + 1:02d}", index=i, body_mass_kg=float(mass[i]),
            height_m=float(height[i]), rest_w_per_kg=float(rest[i]),
            net_walking_w_per_kg=float(walk[i]), power_off_penalty=POWER_OFF_PENALTY,
            intercept_pct=float(intercept[i]), seed=int(seed),
        )
        for i in range(n)
    ]


@dataclass(frozen=True)
class Delivered:
    """What the twin delivered in one trial (the inputs of the response models).

    end_timing_pct / magnitude_nm_per_kg: from the stride-averaged actual torque (NaN / 0 for
    the references); hip_positive_w / hip_negative_w: mean biological hip work rates, W
    (negative <= 0), with the exo torque; the *_unassisted ones with the exo torque removed.
    """

    kind: str
    end_timing_pct: float = float("nan")
    magnitude_nm_per_kg: float = 0.0
    hip_positive_w: float = 0.0
    hip_negative_w: float = 0.0
    hip_positive_unassisted_w: float = 0.0
    hip_negative_unassisted_w: float = 0.0


def hip_work_rates_w(
    t_s: np.ndarray, hip_angle_rad: np.ndarray, total_ext_moment_nm: np.ndarray,
    exo_torque_nm: np.ndarray,
) -> tuple[float, float, float, float]:
    """Mean positive and negative biological hip power, W, with and without the exo torque.

    Biological extension moment = total - exo (extension positive); power = moment x
    extension velocity (-d theta/dt, theta flexion positive), summed over legs when the arrays
    are (n, 2). Returns (W+, W-, W+_0, W-_0) averaged over the record's duration.
    """
    t = np.asarray(t_s, dtype=float)
    omega_ext = -np.gradient(np.asarray(hip_angle_rad, dtype=float), t, axis=0)
    total = np.asarray(total_ext_moment_nm, dtype=float)
    bio = total - np.asarray(exo_torque_nm, dtype=float)
    span = t[-1] - t[0]

    def rates(moment):
        p = moment * omega_ext
        p = p.sum(axis=1) if p.ndim == 2 else p
        pos = np.trapezoid(np.clip(p, 0.0, None), t) / span
        neg = np.trapezoid(np.clip(p, None, 0.0), t) / span
        return float(pos), float(neg)

    return (*rates(bio), *rates(total))


def steady_net_w_per_kg(
    model: str,
    p: VirtualParticipant,
    d: Delivered,
    rng: np.random.Generator,
    trial_noise_sd_pct: float = TRIAL_NOISE_SD_PCT,
) -> float:
    """Steady-state net metabolic power of one trial, W/kg (module doc), with trial noise."""
    if model not in MODELS:
        raise InputError(f"unknown metabolic model {model!r}; choose one of {', '.join(MODELS)}")
    if model == "landscape":
        raise ValueError("the landscape model has a training state: use "
                         "hipexo.twin.landscape.LandscapeParticipant.net_w_per_kg")
    if d.kind not in KINDS:
        raise InputError(f"unknown condition kind {d.kind!r}")
    n = p.net_walking_w_per_kg
    if model == "empirical":
        po = n * (1.0 + p.power_off_penalty)
        if d.kind == "powered":
            change = EMPIRICAL_MAG_TIM_PCT * d.magnitude_nm_per_kg * d.end_timing_pct
            base = po * (1.0 + (change + p.intercept_pct) / 100.0)
        else:
            base = po if d.kind == "power_off" else n
    else:
        po = n * (1.0 + ADDED_MASS_COST_PER_KG * EXO_MASS_KG)
        if d.kind == "powered":
            saved_w = (d.hip_positive_unassisted_w - d.hip_positive_w) / MUSCLE_EFFICIENCY_POSITIVE \
                + (d.hip_negative_unassisted_w - d.hip_negative_w) / MUSCLE_EFFICIENCY_NEGATIVE
            base = po - saved_w / p.body_mass_kg + po * p.intercept_pct / 100.0
        else:
            base = po if d.kind == "power_off" else n
    return float(base * (1.0 + rng.normal(0.0, trial_noise_sd_pct) / 100.0))


def gross_w(p: VirtualParticipant, net_w_per_kg: float) -> float:
    """Gross metabolic power, W, of a net walking power (W/kg) on top of standing rest."""
    return (p.rest_w_per_kg + net_w_per_kg) * p.body_mass_kg
