"""`hipexo metabolic FILE`: breath-by-breath file -> steady-state metabolic power."""

from __future__ import annotations

from pathlib import Path

import typer

from hipexo.commands import flags as F
from hipexo.commands.common import JSON_OPTION, OUT_OPTION, SIMULATED_LABEL, emit, out_dir


def metabolic(
    file: Path = typer.Argument(
        ..., help="Breath-by-breath file: generic CSV (units in the header) or Cosmed xlsx/csv."
    ),
    mass: float = typer.Option(
        None, "--mass", callback=F.body_mass, help="Body mass, kg [default: the weight stored in the file]."
    ),
    method: str = typer.Option(
        "exp", "--method", help="exp: first-order asymptote after --start; mean: final 2 min."
    ),
    start: float = typer.Option(
        None, "--start", callback=F.FINITE, help="Trial start (the condition change), s in the file's time."
    ),
    end: float = typer.Option(None, "--end", callback=F.FINITE, help="Trial end, s in the file's time."),
    rest: Path = typer.Option(
        None, "--rest", help="Standing-rest file; adds net = walking - rest (mean of final 2 min)."
    ),
    equation: str = typer.Option("brockway", "--equation", help="brockway | peronnet | weir."),
    tau_fit: bool = typer.Option(False, "--tau-fit", help="Fit tau instead of fixing it (exp)."),
    tau: float = typer.Option(42.0, "--tau", callback=F.TAU, help="Fixed time constant for exp, s."),
    out: Path = OUT_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """Steady-state metabolic power (Brockway) of one trial, W and W/kg, with a plot."""
    from hipexo.analysis.metabolic import (
        EQUATIONS,
        estimate_metabolic_power,
        net_metabolic_power_w_per_kg,
    )
    from hipexo.errors import InputError
    from hipexo.io.gas import read_gas_file

    method = method.lower()
    if method not in ("exp", "mean"):
        raise InputError(f"--method must be exp or mean, got {method!r}")
    if equation.lower() not in EQUATIONS:
        raise InputError(f"--equation must be one of {', '.join(EQUATIONS)}, got {equation!r}")
    if tau_fit and method != "exp":
        raise InputError("--tau-fit applies to --method exp only")
    if not tau > 0:
        raise InputError(f"--tau must be positive, got {tau}")

    from hipexo.config.plausibility import check_body_mass, check_breaths, check_metabolic_w_per_kg

    breaths = read_gas_file(file)
    check_breaths(breaths["vo2_ml_per_s"], breaths["vco2_ml_per_s"], str(file))
    body_mass = mass if mass is not None else breaths.attrs.get("body_mass_kg")
    if body_mass is None:
        raise InputError(f"{file}: no body mass in the file; give --mass KG")
    check_body_mass(body_mass, f"{file}" if mass is None else "--mass")
    try:
        est = estimate_metabolic_power(
            breaths, method=method, start_s=start, end_s=end, equation=equation, tau_s=tau,
            fit_tau=tau_fit,
        )
    except InputError as exc:  # name the file the problem belongs to
        raise InputError(f"{file}: {exc}") from None
    check_metabolic_w_per_kg(est.w_per_kg(body_mass), str(file))
    simulated = bool(breaths.attrs.get("simulated"))
    warnings = short_trial_warnings(est, method)
    result = {
        "file": str(file),
        "format": breaths.attrs.get("format"),
        "method": method,
        "equation": est.equation,
        "gross_w": est.gross_w,
        "gross_w_per_kg": est.w_per_kg(body_mass),
        "gross_w_se": est.steady.se,
        "body_mass_kg": float(body_mass),
        "tau_s": est.steady.tau_s,
        "tau_fitted": est.steady.tau_fitted,
        "start_s": est.steady.start_s,
        "end_s": est.steady.end_s,
        "breaths": est.breaths,
        "rer_mean": est.rer_mean,
        "rer_flagged_windows": est.rer_flagged,
        "dropped_rows": int(breaths.attrs.get("dropped_rows", 0)),
        "simulated": simulated,
        "warnings": warnings,
    }
    if method == "exp":
        result["initial_w"] = est.steady.y0
    if rest is not None:
        rest_breaths = read_gas_file(rest)
        check_breaths(rest_breaths["vo2_ml_per_s"], rest_breaths["vco2_ml_per_s"], f"{rest} (rest)")
        try:
            rest_est = estimate_metabolic_power(rest_breaths, method="mean", equation=equation)
        except InputError as exc:
            raise InputError(f"{rest} (rest): {exc}") from None
        simulated = simulated or bool(rest_breaths.attrs.get("simulated"))
        result.update(
            rest_w=rest_est.gross_w,
            rest_w_per_kg=rest_est.w_per_kg(body_mass),
            net_w=est.gross_w - rest_est.gross_w,
            net_w_per_kg=net_metabolic_power_w_per_kg(est.gross_w, rest_est.gross_w, body_mass),
            rest_dropped_rows=int(rest_breaths.attrs.get("dropped_rows", 0)),
            simulated=simulated,
        )
    if simulated:
        result["label"] = SIMULATED_LABEL
    folder = out_dir("metabolic", out)
    result["plot"] = _plot(folder / "metabolic.png", breaths, est, body_mass, simulated, file)
    for w in warnings:  # stderr too: a --json reader and a terminal user both see it
        typer.echo(f"hipexo metabolic: warning: {w}", err=True)
    emit(result, as_json, title=f"hipexo metabolic: {file}")


def short_trial_warnings(est, method: str) -> list[str]:
    """Warnings when the trial is too short or has too few breaths for the estimator."""
    from hipexo.config.defaults import SHORT_TRIAL_MIN_BREATHS, SHORT_TRIAL_TAU_MULTIPLE

    s = est.steady  # (the mean method already refuses a trial shorter than its window)
    out = []
    if method == "exp" and s.end_s - s.t0_s < SHORT_TRIAL_TAU_MULTIPLE * s.tau_s:
        out.append(f"the trial spans {s.end_s - s.t0_s:.0f} s after the transition, less than "
                   f"{SHORT_TRIAL_TAU_MULTIPLE:g} tau ({SHORT_TRIAL_TAU_MULTIPLE * s.tau_s:.0f} s): "
                   "the steady state is mostly extrapolated")
    if est.breaths < SHORT_TRIAL_MIN_BREATHS:
        out.append(f"only {est.breaths} breaths in the trial (fewer than {SHORT_TRIAL_MIN_BREATHS}): "
                   "the estimate is noisy")
    return out


def _plot(path: Path, breaths, est, body_mass: float, simulated: bool, file: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from hipexo.analysis.metabolic import metabolic_power_w

    t_all = breaths["time_s"].to_numpy()
    p_all = metabolic_power_w(breaths["vo2_ml_per_s"], breaths["vco2_ml_per_s"], est.equation)
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=110)
    used = (t_all >= est.steady.start_s) & (t_all <= est.steady.end_s)
    ax.plot(t_all[~used], p_all[~used] / body_mass, "o", ms=3, color="0.7", label="other breaths")
    ax.plot(t_all[used], p_all[used] / body_mass, "o", ms=3.5, color="tab:blue",
            label=f"breaths used ({est.breaths})")
    tc = np.linspace(est.steady.t0_s, est.steady.end_s, 300)
    if est.steady.method == "exp":
        how = f"exp fit, tau {est.steady.tau_s:.1f} s" + (" (fitted)" if est.steady.tau_fitted else "")
        ax.plot(tc, est.steady.curve(tc) / body_mass, "-", color="tab:red", lw=2, label=how)
        ax.axvline(est.steady.t0_s, color="0.4", ls=":", lw=1, label="transition")
    else:
        how = "mean of final 2 min"
        ax.plot(tc, est.steady.curve(tc) / body_mass, "-", color="tab:red", lw=2, label=how)
    ax.axhline(est.gross_w / body_mass, color="tab:red", ls="--", lw=1,
               label=f"steady state {est.gross_w / body_mass:.2f} W/kg")
    for w in est.rer_flagged:
        ax.axvspan(w["start_s"], w["end_s"], color="tab:orange", alpha=0.2)
    if est.rer_flagged:
        ax.plot([], [], "s", color="tab:orange", alpha=0.4, label="RER > 1.0")
    ax.set_xlabel("time in file (s)")
    ax.set_ylabel(f"metabolic power, {est.equation} (W/kg)")
    title = f"{Path(file).name}: {how}"
    if simulated:
        title = f"{SIMULATED_LABEL}\n{title}"
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
