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


def _plot(result, path: Path, title: str, kind: str = "biological") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hipexo.analysis.limb_power import BURSTS, curve_bursts

    colours = dict(zip(BURSTS, ("tab:red", "tab:green", "tab:orange", "tab:blue"), strict=True))
    rows = 1 + int(result.has_moments) + int(result.has_hip_power)
    fig, axes = plt.subplots(rows, 2, figsize=(11, 3.6 * rows), sharex=True, squeeze=False)
    for col, leg in enumerate(("r", "l")):
        r = result.legs[leg]
        side = "right" if leg == "r" else "left"
        x = np.linspace(0, 100, r.curves["limb_power_w"].shape[1])
        panels = [("limb_power_w", "limb power (W/kg)")]
        if result.has_moments:
            panels.insert(0, ("hip_bio_moment_nm", f"{kind} hip moment (Nm/kg, extension +)"))
        if result.has_hip_power:
            panels.insert(1, ("hip_bio_power_w", f"{kind} hip power (W/kg)"))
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


def _csv_cell(v) -> str:
    """A cell as pandas' to_csv(float_format="%.6g") writes it (NaN empty), without pandas'
    ~0.4 s import for a short trial."""
    if isinstance(v, bool | str):
        return str(v)
    if isinstance(v, float):
        return "" if v != v else f"{v:.6g}"
    return str(v)


def _write_csv(result, path: Path, simulated: bool, kind: str = "biological") -> Path:
    import csv

    import numpy as np

    from hipexo.analysis.moments import mean_positive

    rows = []
    name = "bio" if kind == "biological" else "total"
    for leg, r in result.legs.items():
        hip = (mean_positive(r.curves["hip_bio_moment_nm"]) if "hip_bio_moment_nm" in r.curves
               else np.full(len(r.outliers), np.nan))
        power = r.curves.get("hip_bio_power_w")
        for k in range(len(r.outliers)):
            a, b = r.stride_bounds_s[k]
            off = r.toe_offs_s[(r.toe_offs_s > a) & (r.toe_offs_s < b)]
            row = {"leg": leg, "stride": k, "start_s": a, "end_s": b,
                   "stride_time_s": r.stride_time_s[k], "outlier": bool(r.outliers[k]),
                   "toe_off_s": off[0] if off.size else np.nan,
                   "stance_pct": 100 * (off[0] - a) / (b - a) if off.size else np.nan,
                   "work_bursts": int(r.n_bursts[k])}
            row.update({f"{b_}_j": r.burst_work_j[b_][k] for b_ in r.burst_work_j})
            row[f"hip_{name}_moment_mean_positive_nm"] = hip[k]
            if power is not None:  # stride-mean hip power = net hip work / stride time
                row[f"hip_{name}_power_mean_w"] = float(power[k].mean())
            if simulated:
                row["data"] = "simulated"
            rows.append(row)
    columns = list(dict.fromkeys(k for row in rows for k in row))
    with path.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        w.writerows([_csv_cell(row.get(c, float("nan"))) for c in columns] for row in rows)
    return path


_BELT_HELP = ("Speed (m/s) of the ground under the feet in the GRF's frame: a treadmill's belt speed "
              "for GRF recorded in the lab (the analysis then runs in the belt's frame, where the "
              "stance foot is at rest), 0 for overground walking. Default: estimated from the foot "
              "markers (C3D or --markers), else the study.json of a study folder, else 0 with a note.")


def biomech(
    grf: Path = typer.Option(..., "--grf", help="GRF file: OpenSim .mot/.sto, .c3d, or a hipexo .h5 log."),
    external_loads: Path | None = typer.Option(
        None, "--external-loads",
        help="OpenSim ExternalLoads XML: force identifiers on calcn_r / calcn_l [default: one beside --grf "
             "whose datafile names it]."),
    right: str | None = typer.Option(
        None, "--right",
        help="Only when the names do not say (the usual conventions are detected): right-leg force column "
             "prefix, e.g. 'ground_force_r_v' for columns ground_force_r_vx/vy/vz; C3D: platform number."),
    left: str | None = typer.Option(None, "--left", help="Left-leg prefix or C3D platform number (with --right)."),
    moments: Path | None = typer.Option(
        None, "--moments", help="Inverse-dynamics .sto with hip_flexion_r_moment, hip_flexion_l_moment (N m), or a study's moments.h5."),
    exo_force: Path | None = typer.Option(
        None, "--exo-force", help="Load-cell force: hipexo log, .mot/.sto or CSV with measured_force_n_r/_l."),
    no_exo: bool = typer.Option(
        False, "--no-exo", help="No exoskeleton worn: the inverse-dynamics moment is the biological one."),
    kinematics: Path | None = typer.Option(
        None, "--kinematics", help="Inverse-kinematics .mot with hip_flexion_r/_l: adds hip joint power."),
    markers: Path | None = typer.Option(
        None, "--markers", help="Marker .trc (OpenSim frame, y up) with foot markers: estimates --belt-speed."),
    mass: float | None = typer.Option(
        None, "--mass", callback=F.body_mass,
        help="Body mass without the exoskeleton, kg [default: GRF mass minus --exo-mass]."),
    exo_mass: float | None = typer.Option(
        None, "--exo-mass", callback=F.FINITE,
        help="Mass the plates carry besides the body, kg [default: 5.77 (the paper's exo) when an exo "
             "force is given or logged, else 0]."),
    belt_speed: float | None = typer.Option(None, "--belt-speed", callback=F.BELT_SPEED, help=_BELT_HELP),
    cutoff: float = typer.Option(6.0, "--cutoff", callback=F.CUTOFF, help="GRF low-pass cutoff, Hz (zero-lag Butterworth; 0 = no filter)."),
    up_axis: str = typer.Option("z", "--up-axis", help="C3D lab vertical axis (x, y, z, -x ...)."),
    forward_axis: str = typer.Option("x", "--forward-axis", help="C3D lab walking direction."),
    plot: bool = typer.Option(
        False, "--plot", help="Also draw stride_curves.png (matplotlib; ~0.5 s more start-up)."),
    out: Path | None = OUT_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """One trial's stride curves, hip moment and power, and individual-limb work rates.

    Example: hipexo biomech --grf walk_grf.mot --moments walk_id.sto --exo-force exo.h5
    """
    import json

    from hipexo.analysis.belt_speed import frame_mismatch
    from hipexo.analysis.biomech import analyse_trial
    from hipexo.config.defaults import EXO_MASS_KG
    from hipexo.errors import InputError
    from hipexo.io.grf import EXO_FORCE_SIGNAL, load_grf, load_leg_signal

    if mass is not None and not mass > 0:
        raise InputError(f"--mass must be positive, got {mass:g}")
    if exo_mass is not None and not exo_mass >= 0:
        raise InputError(f"--exo-mass must be 0 or more, got {exo_mass:g}")
    if (right is None) != (left is None):
        raise InputError("give both --right and --left, or neither")
    if no_exo and exo_force is not None:
        raise InputError("--no-exo and --exo-force contradict each other")
    trial = load_grf(grf, external_loads=external_loads, right=right, left=left,
                     up_axis=up_axis, forward_axis=forward_axis)
    notes = list(trial.notes)
    if moments is not None:
        from hipexo.study.recordings import read_moments

        moment_series = read_moments(moments)
    else:
        moment_series = None
    exo_series, exo_source = None, None
    if exo_force is not None:
        exo_series, exo_source = load_leg_signal(exo_force, EXO_FORCE_SIGNAL), str(exo_force)
    elif not no_exo and all(f"{EXO_FORCE_SIGNAL}_{leg}" in trial.signals for leg in ("r", "l")):
        exo_series = (trial.t_s, {leg: trial.signals[f"{EXO_FORCE_SIGNAL}_{leg}"] for leg in ("r", "l")})
        exo_source = str(grf)
    angle_series = (_leg_table(kinematics, {"r": "hip_flexion_r", "l": "hip_flexion_l"}, degrees_to_rad=True)
                    if kinematics else None)
    speed, speed_source = _belt_speed(belt_speed, trial, markers, grf)
    if speed_source.startswith("none"):
        notes.append("belt speed 0 m/s (lab frame): right for overground walking; for a treadmill give "
                     "--belt-speed or foot markers")
    result = analyse_trial(
        trial.t_s, trial.force_n["r"], trial.force_n["l"], mass_kg=mass, belt_speed_m_per_s=speed,
        hip_flexion_moment_nm=moment_series, exo_force_n=exo_series if moment_series else None,
        hip_flexion_angle_rad=angle_series, cutoff_hz=cutoff,
    )
    # the mass: the plates carry body + exoskeleton; work rates and moments are per body mass,
    # as in the study (participants' body mass), so the exo's mass comes off the GRF mass
    worn = exo_series is not None and not no_exo
    extra = 0.0 if no_exo else (exo_mass if exo_mass is not None else (EXO_MASS_KG if worn else 0.0))
    study_mass = _study_mass(grf) if mass is None else None
    if study_mass is not None:  # the study's own mass: its numbers and these agree
        result.mass_kg, mass_source = study_mass
    elif mass is None:
        result.mass_kg = result.system_mass_kg - extra
        if not result.mass_kg > 0:
            raise InputError(f"body mass from the GRF ({result.system_mass_kg:.1f} kg) minus --exo-mass "
                             f"({extra:g} kg) is not positive")
        mass_source = (f"GRF mass {result.system_mass_kg:.2f} kg minus {extra:g} kg exoskeleton"
                       + ("" if worn or exo_mass is not None else " (no exo force given: --exo-mass if one was worn)"))
    else:
        mass_source = "--mass"
    from hipexo.config.plausibility import check_biomech_result

    check_biomech_result(result, mass_given=mass, grf=str(grf), moments=str(moments) if moments else None)
    folder = out_dir("biomech", out)
    title = f"{grf.name}: stride curves (mean +- SD, outlier strides removed)"
    if trial.simulated:
        title = f"{SIMULATED_LABEL}\n{title}"
    kind = "biological" if (exo_series is not None or no_exo) else "total"
    summary = result.summary()
    notes += result.notes
    if moment_series is not None and kind == "total":
        notes.append("no --exo-force: the hip moment is the total (biological + exoskeleton) moment; "
                     "give --exo-force, or --no-exo when no exoskeleton was worn")
        for key in ("hip_bio_moment_mean_nm_per_kg", "hip_bio_moment_mean_nm_per_kg_per_leg"):
            summary[key.replace("_bio_", "_total_")] = summary.pop(key)
    if frame_mismatch(summary["work_rate_w_per_kg"]):
        warn = (f"push-off work is below rebound on both legs: the GRF's frame and the belt speed "
                f"({speed:g} m/s, {speed_source}) probably do not match (a treadmill recorded in the "
                "lab frame needs --belt-speed)")
        notes.append("warning: " + warn)
        typer.echo(f"hipexo biomech: warning: {warn}", err=True)
    summary.update({
        "mass_kg": result.mass_kg,
        "mass_source": mass_source,
        "exo_mass_kg": extra,
        "belt_speed_m_per_s": speed,
        "belt_speed_source": speed_source,
        "hip_moment": None if moment_series is None else kind,
        "grf_source": trial.source,
        "grf_components": trial.components,
        "exo_force_source": exo_source if moment_series else None,
        "simulated": trial.simulated,
        "notes": notes,
        "plot": _plot(result, folder / "stride_curves.png", title, kind) if plot else None,
        "strides_csv": _write_csv(result, folder / "strides.csv", trial.simulated, kind),
    })
    if trial.simulated:
        summary = {"label": SIMULATED_LABEL, **summary}
    (folder / "summary.json").write_text(json.dumps(jsonable(summary), indent=1) + "\n")
    emit(summary, as_json, "hipexo biomech" + (" (SIMULATED)" if trial.simulated else ""))


def _belt_speed(given: float | None, trial, markers: Path | None, grf: Path) -> tuple[float, str]:
    """(speed m/s, where it came from): the flag, the foot markers, a study.json, or 0."""
    import json

    import numpy as np

    from hipexo.analysis.belt_speed import speed_from_feet
    from hipexo.analysis.events import contact_events
    from hipexo.errors import InputError

    if given is not None:
        if not np.isfinite(given):
            raise InputError(f"--belt-speed must be a finite number of m/s, got {given}")
        return float(given), "--belt-speed"
    feet, source = trial.feet, "foot markers in the C3D"
    if markers is not None:
        from hipexo.io.grf import foot_tracks
        from hipexo.io.trc import read_trc

        m = read_trc(markers)
        feet, source = foot_tracks(m.t_s, m.labels, m.xyz_m), f"foot markers in {markers.name}"
        if feet is None:
            raise InputError(f"{markers}: no foot markers of both legs (RHEE/LHEE, RTOE/LTOE ...)")
    if feet is not None:
        events = {leg: contact_events(trial.t_s, trial.force_n[leg][:, 1]) for leg in ("r", "l")}
        try:
            speed = speed_from_feet(feet.t_s, {leg: x[:, 0] for leg, x in feet.xyz_m.items()},
                                    {leg: e.heel_strikes_s for leg, e in events.items()},
                                    {leg: e.toe_offs_s for leg, e in events.items()})
        except InputError as exc:
            raise InputError(f"{markers or grf}: {exc}") from None
        return round(speed, 3), source
    root = _study_root(grf)
    if root is not None:
        info = json.loads((root / "study.json").read_text())
        if "belt_speed_m_per_s" in info:
            return float(info["belt_speed_m_per_s"]), str(root / "study.json")
    return 0.0, "none given: lab frame"


def _study_root(grf: Path) -> Path | None:
    """The study folder (study.json) when `grf` is ROOT/participant/condition/<file>."""
    import json

    root = grf.resolve().parent.parent.parent
    try:
        info = json.loads((root / "study.json").read_text())
    except (OSError, ValueError):
        return None
    return root if isinstance(info, dict) else None


def _study_mass(grf: Path) -> tuple[float, str] | None:
    """(body mass kg, source) from the study's participants.csv, as `hipexo study` uses it."""
    import csv

    root = _study_root(grf)
    if root is None or not (root / "participants.csv").exists():
        return None
    participant = grf.resolve().parent.parent.name
    with (root / "participants.csv").open(newline="") as f:
        for row in csv.DictReader(f):
            if row.get("participant") == participant:
                try:
                    return float(row["body_mass_kg"]), f"{root / 'participants.csv'} ({participant})"
                except (KeyError, ValueError):
                    return None
    return None
