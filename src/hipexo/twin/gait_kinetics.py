"""What the walking generator does not give: 3-D belt GRFs and the total hip moment (SIMULATED).

`hipexo.twin.walking.generate_walking` gives hip angles, vertical belt GRFs and heel strikes.
This module adds, for the same samples:

**Fore-aft GRF.** Braking while the foot is ahead of the centre of mass, propulsion once it
is behind, concentrated in the double-support phases (Winter 1991: braking peak ~0.2 body
weight at ~13 % of stance, near zero through mid-stance, zero crossing at ~50 %, propulsive
peak ~0.2 body weight at ~86 %). With stance fraction s in [0, 1) of one contact, a normative
shape f(s) (monotone cubic through those points) and body weight W,

    F_ap(s) = A W (f(s) - c F_v(s) / W),    c = sum f / sum (F_v / W) over that contact,

so every contact's fore-aft impulse is exactly zero (steady speed on the belt: the COM
velocity is periodic) whatever the stance duration; A = 0.20. The individual limb method
then finds its four bursts (collision, rebound, preload, push-off) in every stride.

**Mediolateral GRF.** Medial, proportional to the vertical force: F_z = -c F_v on the right
belt, +c F_v on the left (OpenSim ground frame: x forward, y up, z to the right), c = 0.05.

**Centre of pressure.** Heel to toe along the foot (0.25 m) while the belt carries the foot
back at the belt speed; feet 0.12 m apart.

**Total hip moment (inverse dynamics).** A normative sagittal hip moment per kg over the
stride (extension positive: ~0.4 Nm/kg at heel strike, extension peak ~0.75 Nm/kg at 5 %,
flexion peak ~-0.65 Nm/kg at 50 %, extension again in late swing; after Winter 1991), a
periodic cubic spline. It is the moment of the unassisted walker; with the exoskeleton on,
the total is unchanged and the exoskeleton takes over part of it (biological = total - exo),
the assumption of the paper's analysis. Written flexion-positive like OpenSim's
``hip_flexion_r_moment``.

Example
-------
>>> round(float(hip_moment_nm_per_kg(np.array([0.05]))[0]), 2)
0.75
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline, PchipInterpolator

from hipexo.config.defaults import (
    BELT_SPEED_M_PER_S,
    FOOT_LENGTH_M,
    FORE_AFT_PEAK_BW,
    GRAVITY_M_PER_S2,
    MEDIOLATERAL_GRF_FRACTION,
    STEP_WIDTH_M,
)

# Normative hip moment, Nm/kg, extension positive, at stride % [after Winter 1991].
_MOMENT_PCT = np.array([0.0, 5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 95.0, 100.0])
_MOMENT_NM_PER_KG = np.array(
    [0.40, 0.75, 0.70, 0.35, 0.00, -0.40, -0.65, -0.45, -0.15, 0.02, 0.25, 0.38, 0.40]
)
_MOMENT = CubicSpline(_MOMENT_PCT / 100.0, _MOMENT_NM_PER_KG, bc_type="periodic")

# Normative fore-aft GRF over stance, fraction of its peak [after Winter 1991].
_FORE_AFT = PchipInterpolator(
    [0.0, 0.05, 0.13, 0.25, 0.40, 0.50, 0.60, 0.75, 0.86, 0.95, 1.0],
    [0.0, -0.6, -1.0, -0.30, -0.05, 0.0, 0.05, 0.35, 1.0, 0.6, 0.0],
)


def hip_moment_nm_per_kg(stride_fraction: np.ndarray) -> np.ndarray:
    """Normative total hip moment, Nm/kg, extension positive, at stride fraction (periodic)."""
    return _MOMENT(np.mod(np.asarray(stride_fraction, dtype=float), 1.0))


def stride_fraction(t_s: np.ndarray, heel_strikes_s: np.ndarray) -> np.ndarray:
    """Fraction of the stride (0-1) at each time; before the first and after the last heel
    strike the neighbouring stride's duration is extrapolated."""
    t = np.asarray(t_s, dtype=float)
    hs = np.asarray(heel_strikes_s, dtype=float)
    if hs.size < 2:
        raise ValueError("need at least two heel strikes to define a stride")
    hs = np.concatenate([[hs[0] - (hs[1] - hs[0])], hs, [hs[-1] + (hs[-1] - hs[-2])]])
    while t[0] < hs[0]:
        hs = np.concatenate([[hs[0] - (hs[1] - hs[0])], hs])
    while t[-1] >= hs[-1]:
        hs = np.concatenate([hs, [hs[-1] + (hs[-1] - hs[-2])]])
    i = np.searchsorted(hs, t, side="right") - 1
    return (t - hs[i]) / (hs[i + 1] - hs[i])


@dataclass
class BeltKinetics:
    """3-D GRF and COP per belt, OpenSim ground frame, (n, 2) arrays = (r, l)."""

    t_s: np.ndarray
    force_x_n: np.ndarray  # fore-aft, + forward
    force_y_n: np.ndarray  # vertical, + up
    force_z_n: np.ndarray  # mediolateral, + right
    cop_x_m: np.ndarray
    cop_z_m: np.ndarray
    simulated: bool = True


def _contact_ids(on: np.ndarray) -> np.ndarray:
    """Label each sample with its contact number (0 = swing), contacts counted from 1."""
    start = on & ~np.concatenate([[False], on[:-1]])
    return np.where(on, np.cumsum(start), 0)


def belt_kinetics(
    t_s: np.ndarray,
    grf_vertical_n: np.ndarray,
    *,
    belt_speed_m_per_s: float = BELT_SPEED_M_PER_S,
    mediolateral_fraction: float = MEDIOLATERAL_GRF_FRACTION,
    fore_aft_peak_bw: float = FORE_AFT_PEAK_BW,
) -> BeltKinetics:
    """Fore-aft and mediolateral GRF and COP consistent with the vertical GRF (module doc).

    `grf_vertical_n` is (n, 2) for the right and left belts. A contact is a run of samples
    above 2 % of body weight (far above the generator's ~1 N swing noise; the generator's GRF
    rises and falls through it within a few milliseconds). In swing all outputs are zero.
    """
    t = np.asarray(t_s, dtype=float)
    fv = np.asarray(grf_vertical_n, dtype=float)
    if fv.ndim != 2 or fv.shape != (t.size, 2):
        raise ValueError(f"vertical GRF must be (n, 2) for n = {t.size} samples, got {fv.shape}")
    fx = np.zeros_like(fv)
    fz = np.zeros_like(fv)
    cx = np.zeros_like(fv)
    cz = np.zeros_like(fv)
    weight_n = 2.0 * fv.mean()  # both belts together carry body weight on average
    noise_floor = 0.02 * weight_n
    for j, side in enumerate((1.0, -1.0)):  # right foot at +z, left at -z
        f = fv[:, j]
        on = f > noise_floor
        ids = _contact_ids(on)
        n_c = int(ids.max())
        if n_c == 0:
            continue
        idx = np.arange(t.size)
        first = np.full(n_c + 1, t.size - 1)
        last = np.zeros(n_c + 1, dtype=int)
        np.minimum.at(first, ids[on], idx[on])
        np.maximum.at(last, ids[on], idx[on])
        t_on, dur = t[first].copy(), t[last] - t[first]
        cut = (first == 0) | (last == t.size - 1)  # contacts cut by the record's edges
        cut[0] = False
        whole = ~cut
        whole[0] = False
        typical = float(np.median(dur[whole])) if whole.any() else float(dur[1:].max())
        # an edge contact keeps its intact end and a typical duration
        head = cut & (first == 0)
        t_on[head] = t[last[head]] - typical
        dur[cut] = typical
        dur[0] = 1.0
        s = np.where(on, (t - t_on[ids]) / dur[ids], 0.0)
        w = np.where(on, np.clip(f, 0.0, None), 0.0) / weight_n
        shape = np.where(on, _FORE_AFT(np.clip(s, 0.0, 1.0)), 0.0)
        c = np.bincount(ids, weights=shape, minlength=n_c + 1) / np.maximum(
            np.bincount(ids, weights=w, minlength=n_c + 1), 1e-12)
        c[cut] = 0.0  # a contact cut by the record's edge: its impulse is unknown anyway
        fx[:, j] = np.where(on, fore_aft_peak_bw * weight_n * (shape - c[ids] * w), 0.0)
        fz[:, j] = np.where(on, -side * mediolateral_fraction * weight_n * w, 0.0)
        stance_s = dur[ids]
        x_hs = 0.5 * (belt_speed_m_per_s * stance_s - FOOT_LENGTH_M)
        cx[:, j] = np.where(on, x_hs - belt_speed_m_per_s * s * stance_s + FOOT_LENGTH_M * s, 0.0)
        cz[:, j] = np.where(on, side * 0.5 * STEP_WIDTH_M, 0.0)
    return BeltKinetics(t_s=t, force_x_n=fx, force_y_n=fv.copy(), force_z_n=fz, cop_x_m=cx,
                        cop_z_m=cz)


def total_hip_moment_nm(
    t_s: np.ndarray, heel_strikes_s: dict[str, np.ndarray], mass_kg: float
) -> np.ndarray:
    """(n, 2) total (inverse-dynamics) hip moment, Nm, extension positive, right and left."""
    return np.column_stack([
        mass_kg * hip_moment_nm_per_kg(stride_fraction(t_s, heel_strikes_s[leg]))
        for leg in ("r", "l")
    ])


def com_velocity_m_per_s(t_s: np.ndarray, kin: BeltKinetics, mass_kg: float) -> np.ndarray:
    """(n, 3) COM velocity from the summed belt forces (a = F/m - g), mean removed; for checks."""
    f = np.column_stack([kin.force_x_n.sum(1), kin.force_y_n.sum(1), kin.force_z_n.sum(1)])
    a = f / mass_kg - np.array([0.0, GRAVITY_M_PER_S2, 0.0])
    dt = np.diff(t_s)
    v = np.vstack([np.zeros(3), np.cumsum(0.5 * (a[1:] + a[:-1]) * dt[:, None], axis=0)])
    return v - v.mean(axis=0)
