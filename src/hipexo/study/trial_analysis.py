"""The analysis of one trial from its files in the study layout (paper §2.4).

The same functions serve the virtual study and ``--data``: both read the files, never the
simulator's memory, so a virtual study's folder analysed again gives the same numbers.

Metabolics (`metabolic_trial`): breath file -> Brockway power -> steady state, the mean of the
final 2 min for 5-min trials and the standing rest, the first-order asymptote (tau 42 s) for
2-min trials (the schedule's ``steady_state_method``).

Biomechanics (`biomech_trial`):

1. GRF low-pass 6 Hz (zero lag, `hipexo.analysis.filtering`); heel strikes where each foot's
   vertical force rises through 20 N (`hipexo.analysis.events`).
2. Individual limb method per leg, strides of that leg: v_com from the summed GRF with the mass
   the belts carry (mean vertical GRF / g: body + exoskeleton), in the belt frame (mean forward
   speed = belt speed, study.json, default 1.25 m/s), limb power F . v_com, and its
   collision, rebound, preload and push-off bursts (`hipexo.analysis.limb_power`); work rates
   divided by the participant's body mass, W/kg.
3. Biological hip moment = inverse-dynamics total (extension positive) - load-cell force x
   0.10 m (`hipexo.analysis.moments`), the exo force interpolated onto the moment samples.
4. Strides time-normalised to 101 points; outlier strides (median +- 1.5 IQR band, in vertical
   GRF, limb power or biological moment) removed (`hipexo.analysis.strides`).
5. Per leg, then averaged over the legs: mean positive biological hip extension moment of the
   stride-averaged curve (Nm/kg), mean work rates (W/kg), and the delivered peak magnitude
   and end timing of the stride-averaged actual exo torque (`hipexo.analysis.tracking`).
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import (
    GRF_CUTOFF_HZ,
    LEVER_ARM_M,
    METABOLIC_TAU_S,
    STEADY_STATE_WINDOW_S,
)
from hipexo.errors import InputError
from hipexo.study.layout import GRF_FILE, MOMENT_COLUMNS, MOMENTS_FILE, StudyData

LEGS = ("r", "l")
BURST_COLUMNS = {"collision": "collision_w_per_kg", "rebound": "rebound_w_per_kg",
                 "preload": "preload_w_per_kg", "push_off": "push_off_w_per_kg"}


def metabolic_trial(data: StudyData, participant: str, folder: str, method: str,
                    start_s: float, duration_s: float) -> dict:
    """Steady-state gross metabolic power of one trial (or the standing rest), W."""
    from hipexo.analysis.metabolic import estimate_metabolic_power
    from hipexo.io.gas import read_gas_file

    path = data.breath_file(participant, folder)
    breaths = read_gas_file(path)
    if method not in ("mean", "exp"):
        raise InputError(f"{path}: steady-state method must be 'mean' or 'exp', got {method!r}")
    try:
        # a time-scaled (miniature) study compresses the kinetics too (`hipexo.study.virtual`)
        est = estimate_metabolic_power(breaths, method=method, start_s=start_s,
                                       end_s=start_s + duration_s,
                                       window_s=STEADY_STATE_WINDOW_S * data.time_scale,
                                       tau_s=METABOLIC_TAU_S * data.time_scale)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    return {"gross_w": est.gross_w, "breaths": est.breaths, "rer": est.rer_mean,
            "rer_flagged_windows": len(est.rer_flagged), "steady_state_method": method}


def _exo_signals(path, t_target: np.ndarray) -> tuple[dict, dict]:
    """(force N, actual torque Nm) per leg interpolated onto `t_target`, from the exo file."""
    from hipexo.io.grf import load_leg_signal

    t, force = load_leg_signal(path, "measured_force_n")
    try:
        _, torque = load_leg_signal(path, "actual_torque_nm")
    except InputError:  # a plain load-cell export: the torque the cable applies
        torque = {leg: force[leg] * LEVER_ARM_M for leg in LEGS}
    if t[0] > t_target[0] + 1e-6 or t[-1] < t_target[-1] - 1e-6:
        raise InputError(f"{path}: exo record {t[0]:g}-{t[-1]:g} s does not cover the GRF "
                         f"record {t_target[0]:g}-{t_target[-1]:g} s")
    f = {leg: np.interp(t_target, t, force[leg]) for leg in LEGS}
    tq = {leg: np.interp(t_target, t, torque[leg]) for leg in LEGS}
    return f, tq


def biomech_trial(data: StudyData, participant: str, condition: str, kind: str) -> dict:
    """Stride-wise biomechanics of one trial: {"row": scalars, "curves": 101-point curves}."""
    from hipexo.analysis.events import heel_strikes
    from hipexo.analysis.filtering import lowpass
    from hipexo.analysis.limb_power import limb_power, mass_from_grf, work_bursts
    from hipexo.analysis.moments import biological_hip_moment, mean_positive
    from hipexo.analysis.strides import outlier_strides, time_normalise
    from hipexo.analysis.tracking import delivered_peak_and_end
    from hipexo.io.grf import load_grf
    from hipexo.io.opensim_files import read_table

    folder = data.folder(participant, condition)
    mass = data.mass_kg(participant)
    grf = load_grf(folder / GRF_FILE, **data.grf_legs())
    t = grf.t_s
    fs = grf.sample_rate_hz
    force = {leg: lowpass(grf.force_n[leg], fs, GRF_CUTOFF_HZ) for leg in LEGS}
    moments = read_table(folder / MOMENTS_FILE)
    t_m = moments.time_s
    tol = 1.5 * float(np.median(np.diff(t_m))) if t_m.size > 1 else 0.0  # one sample of slack
    if t_m.size < 2 or t_m[0] > t[0] + tol or t_m[-1] < t[-1] - tol:
        raise InputError(f"{folder / MOMENTS_FILE}: moments {t_m[0]:g}-{t_m[-1]:g} s do not cover "
                         f"the GRF record {t[0]:g}-{t[-1]:g} s")
    m_flex = {leg: np.interp(t, t_m, moments.column(MOMENT_COLUMNS[leg])) for leg in LEGS}
    exo_path = data.exo_file(participant, condition)
    if exo_path is None and kind != "no_exo":
        raise InputError(f"{folder}: no exoskeleton force file ({', '.join(('exo.h5', 'exo_force.csv'))})")
    exo_force, exo_torque = (_exo_signals(exo_path, t) if exo_path is not None else
                             ({leg: np.zeros_like(t) for leg in LEGS},) * 2)
    plates_kg = mass_from_grf(t, force["r"][:, 1] + force["l"][:, 1])
    row: dict = {"participant": participant, "condition": condition}
    curves: dict[str, list[np.ndarray]] = {"hip_bio_moment_nm_per_kg": [], "leg_power_w_per_kg": [],
                                           "exo_torque_nm_per_kg": []}
    per_leg: dict[str, list[float]] = {k: [] for k in
                                       ["hip_bio_moment_mean_nm_per_kg", "delivered_end_timing_pct",
                                        "delivered_magnitude_nm_per_kg", "stride_time_s",
                                        *BURST_COLUMNS.values()]}
    for leg in LEGS:
        hs = heel_strikes(t, force[leg][:, 1])
        if len(hs) < 3:
            raise InputError(f"{folder / GRF_FILE}: fewer than 3 heel strikes on the {leg} belt")
        lp = limb_power(t, force["r"], force["l"], plates_kg, hs,
                        belt_speed_m_per_s=data.belt_speed_m_per_s)
        p_leg = lp.p_right_w if leg == "r" else lp.p_left_w
        bursts = work_bursts(t, p_leg, hs).rates_w_per_kg(mass)
        bio = biological_hip_moment(m_flex[leg], exo_force[leg]) / mass
        c_grf = time_normalise(t, force[leg][:, 1], hs)
        c_pow = time_normalise(t, np.nan_to_num(p_leg) / mass, hs)
        c_bio = time_normalise(t, bio, hs)
        c_exo = time_normalise(t, exo_torque[leg], hs)
        bad = outlier_strides([c_grf, c_pow, c_bio])
        bad |= ~np.isfinite(bursts["push_off"]) | ~np.isfinite(bursts["collision"])
        keep = ~bad
        if not keep.any():
            raise InputError(f"{folder}: no usable stride on the {leg} leg")
        row[f"strides_{leg}"] = int(keep.sum())
        row[f"outlier_strides_{leg}"] = int(bad.sum())
        mean_bio = c_bio[keep].mean(axis=0)
        per_leg["hip_bio_moment_mean_nm_per_kg"].append(float(mean_positive(mean_bio)))
        for burst, col in BURST_COLUMNS.items():
            per_leg[col].append(float(np.mean(bursts[burst][keep])))
        per_leg["stride_time_s"].append(float(np.mean(np.diff(hs)[keep])))
        if kind == "powered":
            mag, end = delivered_peak_and_end(c_exo[keep], mass)
        else:
            mag, end = 0.0, float("nan")
        per_leg["delivered_magnitude_nm_per_kg"].append(mag)
        per_leg["delivered_end_timing_pct"].append(end)
        curves["hip_bio_moment_nm_per_kg"].append(mean_bio)
        curves["leg_power_w_per_kg"].append(c_pow[keep].mean(axis=0))
        curves["exo_torque_nm_per_kg"].append(c_exo[keep].mean(axis=0) / mass)
    for key, values in per_leg.items():
        row[key] = float(np.mean(values))
    return {"row": row, "curves": {k: np.mean(v, axis=0) for k, v in curves.items()}}
