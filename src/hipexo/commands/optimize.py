"""`hipexo optimize`: human-in-the-loop optimisation of the assistance profile.

Three modes (docs/optimize.md):

* virtual (default): `--participant P03 --seed S`, a landscape participant (SIMULATED) walked
  bout by bout at the delivered level, as fast as the physics allows;
* live: `--device sim|udp://HOST:PORT|rig:FILE.toml`, the real-time runtime of `hipexo run`, the profile
  changed through the control process's mailbox (stride boundary, cross-fade), breaths from
  the twin's stream (`--breaths twin`, SIMULATED) or a growing gas-export file (`--breaths FILE`);
* benchmark: `--cohort N --seeds K [--participant-model FILE.py] --optimizer cma,tpe,...`, every
  run in parallel on a participant model (a built-in family or a lab's own file).

After every bout `evaluations.csv`, `session.json` and `optimize_progress.json` are on disk;
`--resume DIR` continues a session where it stopped.
"""

from __future__ import annotations

from pathlib import Path

import typer

from hipexo.commands import flags as F
from hipexo.commands.common import JSON_OPTION, OUT_OPTION, emit
from hipexo.config import defaults as D
from hipexo.optimize.session import run


def optimize(
    participant: str = typer.Option("P01", "--participant", help="Virtual participant (P01...)."),
    seed: int = typer.Option(0, "--seed", callback=F.SEED, help="Seed of the optimiser and the breath noise."),
    cohort_seed: int = typer.Option(0, "--cohort-seed", callback=F.SEED, help="Seed of the virtual cohort."),
    optimizer: str = typer.Option(None, "--optimizer", help=f"cma, bo, grid, random, pycma or tpe (a list with --cohort) [{D.OPTIMIZE_DEFAULT_OPTIMIZER}]."),
    params: str = typer.Option("onset,peak,end,mag", "--params", help="Parameters to optimise (any subset)."),
    bounds: str = typer.Option(None, "--bounds", help="e.g. end=40:65,mag=0.05:0.25 [the deliverable box]."),
    onset: float = typer.Option(None, "--onset", callback=F.PCT, help="Fixed onset, % stride [90]."),
    peak: float = typer.Option(None, "--peak", callback=F.PCT, help="Fixed peak timing, % stride [17]."),
    end_timing: float = typer.Option(None, "--end-timing", callback=F.PCT, help="Fixed end timing, % stride [44.6]."),
    magnitude: float = typer.Option(None, "--magnitude", callback=F.MAGNITUDE, help="Fixed magnitude, Nm/kg [0.11]."),
    mag_max: float = typer.Option(None, "--mag-max", callback=F.MAG_CEILING, help="Magnitude ceiling, Nm/kg [the device's: the fuse rule of hipexo.control.limits over the mass]."),
    mass: float = typer.Option(None, "--mass", callback=F.body_mass, help="Body mass, kg [the participant's; 65.3 live]."),
    budget_min: float = typer.Option(30.0, "--budget-min", callback=F.BUDGET_MIN, help="Walking time, min (baseline included)."),
    bout_s: float = typer.Option(D.OPTIMIZE_BOUT_S, "--bout-s", callback=F.BOUT_S, help="Bout length, s (adaptive: the first)."),
    bout_policy: str = typer.Option("fixed", "--bout-policy", help="fixed or adaptive."),
    baseline_s: float = typer.Option(D.OPTIMIZE_BASELINE_S, "--baseline-s", callback=F.BOUT_S, help="Power-Off baseline bout, s."),
    adaptation: str = typer.Option(None, "--adaptation", help=f"trend (re-measure, pool with the session's own drift), remeasure, none or drift (the SIMULATED drift law) (a list with --cohort) [{D.OPTIMIZE_ADAPTATION}]."),
    remeasure_every: int = typer.Option(D.OPTIMIZE_REMEASURE_EVERY, "--remeasure-every", help="Re-measure the incumbent after this many new candidates."),
    assisted_before_min: float = typer.Option(0.0, "--assisted-before-min", callback=F.ASSISTED_MIN, help="Drift law: the wearer's assisted walking before this session, min."),
    prior: str = typer.Option(None, "--prior", help="off, or simulated: start CMA-ES and BO from the SIMULATED prior (a list with --cohort) [off]."),
    prior_from: list[Path] = typer.Option(None, "--prior-from", help="Start CMA-ES and BO from the final profiles of these earlier session folders (repeat the flag)."),
    participant_model: str = typer.Option(None, "--participant-model", help="Benchmark: a participant-model FILE.py or a built-in family [landscape]."),
    resume: Path = typer.Option(None, "--resume", help="Continue the session in this folder."),
    device: str = typer.Option(None, "--device", help="Live: sim, udp://HOST:PORT or rig:FILE.toml."),
    bind: str = typer.Option(None, "--bind", help="Live: local address for a non-loopback device."),
    key_file: Path = typer.Option(None, "--key-file", help="Live: UDP bridge key file (HMAC) [$HIPEXO_BRIDGE_KEY]."),
    allow_keyless: bool = typer.Option(False, "--allow-keyless", help="Live: a device beyond loopback without a bridge key (an isolated link only)."),
    breaths: str = typer.Option(None, "--breaths", help="Live: twin (SIMULATED) or a growing gas-export file."),
    gas_offset_s: float = typer.Option(0.0, "--gas-offset-s", callback=F.GAS_OFFSET, help="Live: file time at the run's start, s."),
    gas_timeout_s: float = typer.Option(D.OPTIMIZE_GAS_TIMEOUT_S, "--gas-timeout-s", callback=F.GAS_TIMEOUT, help="Live: safe stop when the file stops growing this long, s."),
    rest: float = typer.Option(None, "--rest-w-per-kg", callback=F.REST_W_PER_KG, help="Live, file: standing rest, W/kg [1.4]."),
    console_on: bool = typer.Option(False, "--console", help="Live: serve the console page with the optimiser's progress (prints its address)."),
    console_port: int = typer.Option(None, "--console-port", callback=F.PORT, help="Live: console port [8770; 0 = any free]."),
    config: Path = typer.Option(None, "--config", help="Live: TOML/JSON file with a controller table (as hipexo run)."),
    cohort: int = typer.Option(None, "--cohort", callback=F.COHORT, help="Benchmark: number of participants of the model."),
    seeds: int = typer.Option(1, "--seeds", callback=F.SEEDS, help="Benchmark: seeds per participant."),
    workers: int = typer.Option(D.STUDY_WORKERS, "--workers", callback=F.WORKERS, help="Benchmark: local processes."),
    scheduler: str = typer.Option(None, "--scheduler", help="Benchmark: Dask scheduler address."),
    out: Path = OUT_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """Find the wearer's best onset, peak, end and magnitude while they walk."""
    settings = {
        "participant": participant, "seed": seed, "cohort_seed": cohort_seed, "optimizer": optimizer,
        "params": params, "bounds": bounds, "mag_max": mag_max, "mass": mass,
        "fixed": {"onset_pct": onset, "peak_pct": peak, "end_pct": end_timing, "magnitude_nm_per_kg": magnitude},
        "budget_s": budget_min * 60.0, "bout_s": bout_s, "bout_policy": bout_policy,
        "baseline_s": baseline_s, "adaptation": adaptation, "remeasure_every": remeasure_every,
        "prior": prior, "prior_from": [str(p) for p in prior_from or []],
        "assisted_before_s": 60.0 * assisted_before_min, "device": device, "bind": bind,
        "key_file": None if key_file is None else str(key_file), "allow_keyless": allow_keyless, "breaths": breaths,
        "gas_offset_s": gas_offset_s, "gas_timeout_s": gas_timeout_s, "rest_w_per_kg": rest,
        "console": console_on, "console_port": console_port,
        "config_file": None if config is None else str(config), "file_config": None,
        "participant_model": participant_model, "cohort": cohort, "seeds": seeds, "workers": workers,
        "scheduler": scheduler, "resume": resume, "out": resume if resume is not None else out,
    }
    result, title = run(settings)
    emit(result, as_json, title)
