"""`hipexo biomech`: one trial's GRF, hip moments and exo force to stride curves and work rates."""

from __future__ import annotations

from pathlib import Path

import typer

from hipexo.commands import flags as F
from hipexo.commands.common import JSON_OPTION, OUT_OPTION, SIMULATED_LABEL, emit, jsonable, out_dir


def _leg_table(path: Path, names: dict[str, str], degrees_to_rad: bool = False):
    """(t, {"r", "l"}) from an OpenSim table's columns `names` (leg -> column)."""
    import numpy as np

    from hipexo.io.grf import check_time
    from hipexo.io.opensim_files import read_table

    table = read_table(path)
    t = check_time(table.time_s, path)
    values = {leg: table.column(col) for leg, col in names.items()}
    if degrees_to_rad and table.in_degrees is not False:
        values = {leg: np.deg2rad(v) for leg, v in values.items()}
    return t, values


def _plot(result, path: Path, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hipexo.analysis.limb_power import BURSTS, curve_bursts

    colours = dict(zip(BURSTS, ("tab:red", "tab:green", "tab:orange", "tab:blue"), strict=True))
    rows = 2 if result.has_moments else 1
    fig, axes = plt.subplots(rows, 2, figsize=(11, 3.6 * rows), sharex=True, squeeze=False)
    for col, leg in enumerate(("r", "l")):
        r = result.legs[leg]
        side = "right" if leg == "r" else "left"
        x = np.linspace(0, 100, r.curves["limb_power_w"].shape[1])
        panels = [("limb_power_w", "limb power (W/kg)")]
        if result.has_moments:
            panels.insert(0, ("hip_bio_moment_nm", "biological hip moment (Nm/kg, extension +)"))
        for row, (name, label) in enumerate(panels):
            ax = axes[row, col]
            curves = r.curves[name][r.kept] / result.mass_kg
            mean, sd = curves.mean(axis=0), curves.std(axis=0)
            ax.fill_between(x, mean - sd, mean + sd, color="0.85", label="+-1 SD")
            for c in curves[:: max(1, len(curves) // 15)]:
                ax.plot(x, c, color="0.6", lw=0.5)
            ax.plot(x, mean, color="k", lw=2, label=f"mean of {len(curves)} strides")
            ax.axhline(0, color="0.3", lw=0.8)
            if name == "limb_power_w":
                bursts = curve_bursts(x, mean)
                for burst, spans in bursts.spans.items():
                    for i, (a, b) in enumerate(spans):
                        ax.axvspan(a, b, color=colours[burst], alpha=0.18,
                                   label=burst.replace("_", "-") if i == 0 else None)
            if name == "hip_bio_moment_nm" and "exo_torque_nm" in r.curves:
                exo = r.curves["exo_torque_nm"][r.kept].mean(axis=0) / result.mass_kg
                ax.plot(x, exo, color="tab:purple", lw=1.5, label="exo torque")
            ax.set_ylabel(label)
            ax.set_title(f"{side} leg")
            ax.legend(fontsize=7, loc="best")
        axes[-1, col].set_xlabel("stride (% from heel strike)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _write_csv(result, path: Path, simulated: bool) -> Path:
    import numpy as np
    import pandas as pd

    from hipexo.analysis.moments import mean_positive

    rows = []
    for leg, r in result.legs.items():
        hip = (mean_positive(r.curves["hip_bio_moment_nm"]) if "hip_bio_moment_nm" in r.curves
               else np.full(len(r.outliers), np.nan))
        for k in range(len(r.outliers)):
            row = {"leg": leg, "stride": k, "start_s": r.stride_bounds_s[k, 0], "end_s": r.stride_bounds_s[k, 1],
                   "stride_time_s": r.stride_time_s[k], "outlier": bool(r.outliers[k])}
            row.update({f"{b}_j": r.burst_work_j[b][k] for b in r.burst_work_j})
            row["hip_bio_moment_mean_positive_nm"] = hip[k]
            if simulated:
                row["data"] = "simulated"
            rows.append(row)
    pd.DataFrame(rows).to_csv(path, index=False, float_format="%.6g")
    return path


def biomech(
    grf: Path = typer.Option(..., "--grf", help="GRF file: OpenSim .mot/.sto, .c3d, or a hipexo .h5 log."),
    external_loads: Path | None = typer.Option(
        None, "--external-loads", help="OpenSim ExternalLoads XML: force identifiers on calcn_r / calcn_l."),
    right: str | None = typer.Option(
        None, "--right", help="Right-leg force column prefix (.mot: 'ground_force_v'; C3D: platform number)."),
    left: str | None = typer.Option(None, "--left", help="Left-leg force column prefix or platform number."),
    moments: Path | None = typer.Option(
        None, "--moments", help="Inverse-dynamics .sto with hip_flexion_r_moment, hip_flexion_l_moment (N m)."),
    exo_force: Path | None = typer.Option(
        None, "--exo-force", help="Load-cell force: hipexo log, .mot/.sto or CSV with measured_force_n_r/_l."),
    kinematics: Path | None = typer.Option(
        None, "--kinematics", help="Inverse-kinematics .mot with hip_flexion_r/_l (for hip power)."),
    mass: float | None = typer.Option(None, "--mass", callback=F.body_mass, help="Body mass, kg [default: mean vertical GRF / g]."),
    belt_speed: float = typer.Option(0.0, "--belt-speed", callback=F.BELT_SPEED, help="Treadmill belt speed, m/s (0: lab frame)."),
    cutoff: float = typer.Option(6.0, "--cutoff", callback=F.CUTOFF, help="GRF low-pass cutoff, Hz (zero-lag Butterworth; 0 = no filter)."),
    up_axis: str = typer.Option("z", "--up-axis", help="C3D lab vertical axis (x, y, z, -x ...)."),
    forward_axis: str = typer.Option("x", "--forward-axis", help="C3D lab walking direction."),
    out: Path | None = OUT_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """One trial's stride curves, biological hip moment and individual-limb work rates."""
    import json

    from hipexo.analysis.biomech import analyse_trial
    from hipexo.errors import InputError
    from hipexo.io.grf import EXO_FORCE_SIGNAL, load_grf, load_leg_signal

    if mass is not None and not mass > 0:
        raise InputError(f"--mass must be positive, got {mass:g}")
    if (right is None) != (left is None):
        raise InputError("give both --right and --left, or neither")
    trial = load_grf(grf, external_loads=external_loads, right=right, left=left,
                     up_axis=up_axis, forward_axis=forward_axis)
    moment_series = (_leg_table(moments, {"r": "hip_flexion_r_moment", "l": "hip_flexion_l_moment"})
                     if moments else None)
    exo_series, exo_source = None, None
    if exo_force is not None:
        exo_series, exo_source = load_leg_signal(exo_force, EXO_FORCE_SIGNAL), str(exo_force)
    elif all(f"{EXO_FORCE_SIGNAL}_{leg}" in trial.signals for leg in ("r", "l")):
        exo_series = (trial.t_s, {leg: trial.signals[f"{EXO_FORCE_SIGNAL}_{leg}"] for leg in ("r", "l")})
        exo_source = str(grf)
    angle_series = (_leg_table(kinematics, {"r": "hip_flexion_r", "l": "hip_flexion_l"}, degrees_to_rad=True)
                    if kinematics else None)
    result = analyse_trial(
        trial.t_s, trial.force_n["r"], trial.force_n["l"], mass_kg=mass, belt_speed_m_per_s=belt_speed,
        hip_flexion_moment_nm=moment_series, exo_force_n=exo_series if moment_series else None,
        hip_flexion_angle_rad=angle_series, cutoff_hz=cutoff,
    )
    from hipexo.config.plausibility import check_biomech_result

    check_biomech_result(result, mass_given=mass, grf=str(grf), moments=str(moments) if moments else None)
    folder = out_dir("biomech", out)
    title = f"{grf.name}: stride curves (mean +- SD, outlier strides removed)"
    if trial.simulated:
        title = f"{SIMULATED_LABEL}\n{title}"
    summary = result.summary()
    summary.update({
        "mass_source": "--mass" if mass else "mean vertical GRF / g",
        "grf_source": trial.source,
        "grf_components": trial.components,
        "exo_force_source": exo_source if moment_series else None,
        "simulated": trial.simulated,
        "notes": trial.notes + result.notes,
        "plot": _plot(result, folder / "stride_curves.png", title),
        "strides_csv": _write_csv(result, folder / "strides.csv", trial.simulated),
    })
    if trial.simulated:
        summary["label"] = SIMULATED_LABEL
    (folder / "summary.json").write_text(json.dumps(jsonable(summary), indent=1) + "\n")
    emit(summary, as_json, "hipexo biomech")
