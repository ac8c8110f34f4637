"""Controller and twin configuration from a `--config FILE` and command-line flags.

Precedence: flags over the file over the paper's defaults. Shared by `simulate`, `tune`, `run`
and `emulate`, so that one config file drives all of them.
"""

from __future__ import annotations

from pathlib import Path

#: flag name -> field of ControllerConfig.profile
PROFILE_FLAGS = {"onset": "onset_pct", "peak": "peak_pct", "end_timing": "end_pct",
                 "magnitude": "magnitude_nm_per_kg"}
#: flag name -> field of ControllerConfig
CONTROLLER_FLAGS = {"mass": "body_mass_kg", "kp": "kp", "ki": "ki", "kd": "kd"}
#: flag name -> field of TwinConfig
TWIN_FLAGS = {"stiffness": "spring_stiffness_n_per_m"}


def build_configs(file_cfg: dict, flags: dict, where: str):
    """(ControllerConfig, TwinConfig) from a config dict with flag overrides (None = unset)."""
    from hipexo.config.files import build_model
    from hipexo.control.config import ControllerConfig
    from hipexo.twin.config import TwinConfig

    ctrl = dict(file_cfg.get("controller") or {})
    prof = dict(ctrl.pop("profile", None) or {})
    twin = dict(file_cfg.get("twin") or {})
    for table, names in ((prof, PROFILE_FLAGS), (ctrl, CONTROLLER_FLAGS), (twin, TWIN_FLAGS)):
        for flag, field in names.items():
            if flags.get(flag) is not None:
                table[field] = flags[flag]
    cc = build_model(ControllerConfig, ctrl | {"profile": prof}, f"{where} controller")
    tc = build_model(TwinConfig, twin, f"{where} twin")
    return cc, tc


def configs_from(config: Path | None, **flags):
    """(file dict, ControllerConfig, TwinConfig) from an optional config file and flags."""
    from hipexo.config.files import read_config_file

    file_cfg = read_config_file(config) if config is not None else {}
    where = str(config) if config is not None else "flags"
    return (file_cfg, *build_configs(file_cfg, flags, where))
