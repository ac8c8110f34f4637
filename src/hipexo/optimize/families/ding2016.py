"""A final held-out family, written before any optimiser ran on it, by a session that had seen
no optimiser's score on any family. SIMULATED wearers: a model, never a measurement.

Sources
- Ding, Panizzolo, Siviy, Malcolm, Galiana, Holt & Walsh 2016, J. NeuroEng. Rehabil. 13:87,
  "Effect of timing of hip extension assistance during loaded walking with a soft exosuit":
  8 participants, four hip-extension profiles, early/late start x early/late peak, reduced
  metabolic cost vs unpowered by 5.7 +- 1.5, 8.5 +- 0.9, 6.3 +- 1.4 and 7.1 +- 1.9 %
  (mean +- SE; ESEP, ESLP, LSEP, LSLP); ESLP delivered the most positive exosuit power.
- Quinlivan et al. 2017, Sci. Robot. 2:eaah4416: net metabolic rate "continually decreased"
  with assistance magnitude over the whole tested range (no plateau, no over-assistance).
- The bout error: `_shared.published_error_sd` (Zhang 2017 data as re-analysed by Martin &
  Collins), the only published error law used here.

The model (SIMULATED, this file's own functional form)
The saving comes from the POSITIVE WORK the device does on the hip while the hip extends, and
a penalty from the NEGATIVE work it does while the hip flexes. Each wearer has a hip extension
phase (a lobe of the stride, from late-swing peak flexion `lobe_start_pct` for `lobe_len_pct`)
and a flexion phase (the rest). Hip angular speed is a half-sine in each phase, the flexion
half-sine taller so both swing the same angle. The profile (half-cosine rise from onset to
peak, half-cosine fall to end, unit peak, x magnitude) is integrated against each:

    work_pos = magnitude * mean(shape * speed_ext),  work_neg = magnitude * mean(shape * speed_flex)
    change_pct = -depth(t) * (1 - exp(-work_pos / work_sat)) + NEG_COST * depth_final * work_neg / work_sat

so the timing response is asymmetric (whatever ends past the lobe costs, linearly, while
the gain saturates), onset/peak/end trade along ridges that line up with no axis, and the
magnitude response keeps rising where no torque falls in the flexion phase (Quinlivan 2017)
but turns over where it does (the paper's magnitude x timing interaction). Personal optima:
each wearer's own lobe; on a box's edge when the lobe lies past it.

Adaptation (SIMULATED, [choice]): a power law of practice on the wearer's own assisted time
(Newell & Rosenbloom 1981 form), depth(t) = depth_final (1 - NAIVE_SHORTFALL (1 + t/T0)^-1/2),
and the lobe starts earlier by up to LOBE_SHIFT_PCT over the same curve.
Noise (SIMULATED, [choice] form, published size): a Student-t error (NU degrees of freedom)
with the published mean absolute error for the bout's length (so its SD is ~1.09x the
Gaussian-equivalent SD), plus a carry-over bias toward the previous bout's level that fades
with the bout's length; the reported SE is the error's true SD.
"""

from __future__ import annotations

import math

import numpy as np

from hipexo.optimize.families._shared import (
    FamilyParticipant,
    cohort_base,
    lognormal,
    published_error_sd,
)

# -- Ding 2016: the four conditions and their published means (reproduced by the cohort) ------
# The methods' exact timings were not at hand to this author: these are [choice] stand-ins that
# keep the published design (start early/late x peak early/late, one end, one magnitude).
EARLY_START_PCT, LATE_START_PCT = 78.0, 98.0  # [choice] onset, % stride
EARLY_PEAK_PCT, LATE_PEAK_PCT = 4.0, 28.0  # [choice] peak, % stride
CONDITION_END_PCT = 34.0  # [choice] end of extension assistance, % stride
CONDITION_MAGNITUDE_NM_PER_KG = 0.20  # [choice] a soft-exosuit-sized peak hip extension moment
CONDITIONS = {
    "ESEP": (EARLY_START_PCT, EARLY_PEAK_PCT), "ESLP": (EARLY_START_PCT, LATE_PEAK_PCT),
    "LSEP": (LATE_START_PCT, EARLY_PEAK_PCT), "LSLP": (LATE_START_PCT, LATE_PEAK_PCT),
}
#: Ding 2016 abstract, change vs unpowered, % (negative = saving), and SE (n = 8)
PUBLISHED_CHANGE_PCT = {"ESEP": -5.7, "ESLP": -8.5, "LSEP": -6.3, "LSLP": -7.1}
PUBLISHED_SE_PCT = {"ESEP": 1.5, "ESLP": 0.9, "LSEP": 1.4, "LSLP": 1.9}
PUBLISHED_N = 8
# [choice] the published means are those of TRAINED wearers (Ding 2016's were habituated first):
# the cohort reproduces them once practice() has run out

# -- the wearer's hip phases ---------------------------------------------------------------
LOBE_START_PCT = (90.0, 2.5)  # [fit] with the stand-ins (searched 86-94 %): peak hip flexion of
#                                 terminal swing, ~85-90 % in normative gait; SD between people [choice]
LOBE_LEN_PCT = (64.0, 2.0)  # [choice] extension phase ends at peak hip extension, ~54 % (90 + 64 - 100)
# -- the response ---------------------------------------------------------------------------
# depth: % saving at saturating positive work (trained), log-normal mean [fit] to Ding 2016's four
# means with the stand-ins and WORK_SAT (least squares, the means weighted by 1 / SE^2); CV
# [choice] so the cohort's between-person SD of the four changes, with the error of a 4-min
# measurement, falls inside the 95 % interval of Ding 2016's pooled SD (SE sqrt(8): 4.15 %, df 28)
DEPTH_PCT = (16.0, 0.45)
WORK_SAT = (0.060, 0.25)  # saturation work (Nm/kg x normalised speed): [fit] as above; CV [choice]
NEG_COST = 3.0  # [choice] a unit of negative exo work costs 1.5x the initial gain of a positive one:
#                 the wearer re-does it with muscle at ~25 % efficiency and it disturbs push-off
# -- adaptation and noise -------------------------------------------------------------------
NAIVE_SHORTFALL, PRACTICE_T0_S = 0.30, 300.0  # [choice] a naive wearer gets 70 % of the final saving
LOBE_SHIFT_PCT = 2.0  # [choice] trained wearers begin hip extension (and take assistance) 2 % earlier
NU = 5.0  # [choice] t-distributed bout error: breath-by-breath outliers give heavier tails than a Gaussian
#: mean absolute value of a unit-variance Student-t with NU degrees of freedom
T_MAE_PER_SD = math.exp(math.lgamma((NU + 1) / 2) - math.lgamma(NU / 2)) * 2.0 * math.sqrt(NU) / (
    math.sqrt(math.pi) * (NU - 1.0)) * math.sqrt((NU - 2.0) / NU)
CARRY_FRACTION, CARRY_TAU_S = 0.15, 90.0  # [choice] a short bout keeps 15 % exp(-bout/90 s) of the level before
GRID = np.arange(0.0, 100.0, 0.25)  # % stride, integration grid
TAG = 2016
HELD_OUT = True  # a final check only: never part of a selection


def _shape(onset: float, peak: float, end: float) -> np.ndarray:
    """Unit-peak profile on GRID: half-cosine rise onset->peak, half-cosine fall peak->end."""
    rise = max((peak - onset) % 100.0, 1e-6)
    fall = max((end - peak) % 100.0, 1e-6)
    u = (GRID - onset) % 100.0
    up = 0.5 - 0.5 * np.cos(np.pi * np.minimum(u / rise, 1.0))
    down = 0.5 + 0.5 * np.cos(np.pi * np.clip((u - rise) / fall, 0.0, 1.0))
    return np.where(u < rise, up, np.where(u < rise + fall, down, 0.0))


def hip_speed(lobe_start: float, lobe_len: float) -> tuple[np.ndarray, np.ndarray]:
    """Normalised hip extension speed (its phase) and flexion speed (the rest) on GRID; both
    half-sines sweeping the same angle, so the flexion one is taller."""
    u = (GRID - lobe_start) % 100.0
    ext = np.where(u < lobe_len, np.sin(np.pi * u / lobe_len), 0.0)
    flex_len = 100.0 - lobe_len
    flex = np.where(u >= lobe_len, (lobe_len / flex_len) * np.sin(np.pi * (u - lobe_len) / flex_len), 0.0)
    return ext, flex


def practice(assisted_s: float) -> float:
    """Fraction of the remaining (naive) shortfall still to learn: 1 at t = 0, -> 0."""
    return (1.0 + assisted_s / PRACTICE_T0_S) ** -0.5


class Participant(FamilyParticipant):
    """One SIMULATED wearer (see the module docstring)."""

    def __init__(self, mass_kg, power_off, depth_final, work_sat, lobe_start, lobe_len) -> None:
        super().__init__(mass_kg, power_off)
        self.depth_final = float(depth_final)  # % saving at saturating work, trained
        self.work_sat = float(work_sat)
        self.lobe_start_final = float(lobe_start)  # % stride, trained
        self.lobe_len = float(lobe_len)

    def state(self) -> tuple[float, float]:
        """(depth %, lobe start % stride) now, on the wearer's own assisted clock."""
        left = practice(self.assisted_s)
        return self.depth_final * (1.0 - NAIVE_SHORTFALL * left), self.lobe_start_final + LOBE_SHIFT_PCT * left

    def work(self, profile: dict) -> tuple[float, float]:
        """(positive, negative) work on the hip now, Nm/kg x normalised speed."""
        _, start = self.state()
        ext, flex = hip_speed(start, self.lobe_len)
        m = max(float(profile["magnitude_nm_per_kg"]), 0.0)
        s = _shape(profile["onset_pct"], profile["peak_pct"], profile["end_pct"])
        return m * float(np.mean(s * ext)), m * float(np.mean(s * flex))

    def change_pct(self, profile: dict | None) -> float:
        if profile is None:
            return 0.0
        depth, _ = self.state()
        pos, neg = self.work(profile)
        return -depth * (1.0 - math.exp(-pos / self.work_sat)) + NEG_COST * self.depth_final * neg / self.work_sat

    def estimate(self, level: float, bout_s: float, rng: np.random.Generator) -> tuple[float, float]:
        """The published MEAN ABSOLUTE error for the bout's length (the number published), so
        the SD of this heavier-tailed error is 1 / T_MAE_PER_SD times that MAE."""
        mae = published_error_sd(bout_s) * math.sqrt(2.0 / math.pi) * level  # the helper's SD is MAE sqrt(pi/2)
        sd = mae / T_MAE_PER_SD
        t = float(rng.standard_t(NU)) * math.sqrt((NU - 2.0) / NU)  # unit-variance t
        carry = CARRY_FRACTION * math.exp(-bout_s / CARRY_TAU_S) * (self.last_level - level)
        return level + carry + sd * t, sd


def make_cohort(n: int, seed: int) -> list[Participant]:
    """n SIMULATED wearers, reproducible from seed."""
    out = []
    for rng, mass, off in cohort_base(n, seed, TAG):
        out.append(Participant(
            mass, off,
            depth_final=lognormal(rng, DEPTH_PCT[0], DEPTH_PCT[0] * DEPTH_PCT[1]),
            work_sat=lognormal(rng, WORK_SAT[0], WORK_SAT[0] * WORK_SAT[1]),
            lobe_start=rng.normal(*LOBE_START_PCT) % 100.0,
            lobe_len=rng.normal(*LOBE_LEN_PCT)))
    return out


def condition(name: str) -> dict:
    """One of Ding 2016's four profiles (the [choice] stand-in timings above)."""
    onset, peak = CONDITIONS[name]
    return {"onset_pct": onset, "peak_pct": peak, "end_pct": CONDITION_END_PCT,
            "magnitude_nm_per_kg": CONDITION_MAGNITUDE_NM_PER_KG}
