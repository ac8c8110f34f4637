"""Valid input files of every format the readers take, and a runner of the CLI in-process.

The bad-input tests and the fuzz corpus start from these and break them. Everything is small
(a few strides, a few minutes of breaths) so that a command finishes in well under a second.
"""

from __future__ import annotations

import contextlib
import io
import signal
from pathlib import Path

import numpy as np

from hipexo.cli import main
from hipexo.config.defaults import GRAVITY_M_PER_S2 as G

MASS_KG = 70.0
STRIDE_S = 1.1
RATE_HZ = 500.0


def gait(n_strides: int = 8, mass_kg: float = MASS_KG):
    """(t_s, force_r (n, 3), force_l (n, 3)): a walker whose mean vertical GRF is its weight.

    Each leg carries a half-sine of stance (62 % of the stride), the legs half a stride apart;
    the vertical peak is scaled so that the stride mean of the sum is m g exactly.
    """
    t = np.arange(0.0, n_strides * STRIDE_S, 1.0 / RATE_HZ)
    stance = 0.62 * STRIDE_S
    peak = mass_kg * G * STRIDE_S / (2 * stance * 2 / np.pi)  # mean of 2 half-sines = m g

    def leg(shift):
        tau = np.mod(t - shift, STRIDE_S)
        on = tau < stance
        fy = np.where(on, peak * np.sin(np.pi * tau / stance), 0.0)
        fx = np.where(on, -0.15 * peak * np.sin(2 * np.pi * tau / stance), 0.0)
        return np.column_stack([fx, fy, np.zeros_like(t)])

    return t, leg(0.0), leg(0.5 * STRIDE_S)


def write_grf_mot(path: Path, scale: float = 1.0, mass_kg: float = MASS_KG) -> Path:
    """GRF of `gait` as an OpenSim .mot, columns R_vx.. L_vz (use --right R_v --left L_v)."""
    from hipexo.io.opensim_files import write_table

    t, fr, fl = gait(mass_kg=mass_kg)
    cols = ["time"] + [f"R_v{a}" for a in "xyz"] + [f"L_v{a}" for a in "xyz"]
    return write_table(path, cols, np.column_stack([t, fr * scale, fl * scale]), precision=8)


def write_moments_sto(path: Path, scale: float = 1.0) -> Path:
    """Hip flexion moments, 1 Nm/kg peak for `MASS_KG`, on the GRF's clock."""
    from hipexo.io.opensim_files import write_table

    t, _, _ = gait()
    m = -1.0 * MASS_KG * np.sin(2 * np.pi * t / STRIDE_S) * scale
    return write_table(path, ["time", "hip_flexion_r_moment", "hip_flexion_l_moment"],
                       np.column_stack([t, m, m]))


def write_grf_log(path: Path) -> Path:
    """The vertical GRF of `gait` as a hipexo HDF5 log."""
    from hipexo.io.logfile import write_log

    t, fr, fl = gait()
    return write_log(path, {"t_s": t, "grf_vertical_n_r": fr[:, 1], "grf_vertical_n_l": fl[:, 1],
                            "measured_force_n_r": 0 * t, "measured_force_n_l": 0 * t},
                     simulated=True)


def write_grf_c3d(path: Path) -> Path:
    """The GRF of `gait` as a C3D with two force platforms (lab z up), --right 1 --left 2."""
    from hipexo.io.c3d import write_c3d

    t, fr, fl = gait()
    n = len(t) // 5 * 5
    lab = {k: np.column_stack([f[:n, 0], f[:n, 2], f[:n, 1]]) for k, f in (("r", fr), ("l", fl))}
    analogs = np.column_stack([-lab["r"], np.zeros((n, 3)), -lab["l"], np.zeros((n, 3))])
    labels = [f"{c}{k}" for k in (1, 2) for c in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]
    return write_c3d(path, point_rate_hz=RATE_HZ / 5, marker_labels=["m"],
                     markers=np.zeros((n // 5, 1, 3)), analog_rate_hz=RATE_HZ,
                     analog_labels=labels, analogs=analogs,
                     platform_channels=[(1, 2, 3, 4, 5, 6), (7, 8, 9, 10, 11, 12)])


def breath_rows(minutes: float = 6.0, vo2_ml_per_min: float = 1000.0, rer: float = 0.85):
    """(t_s, vo2, vco2) breaths every 3 s at a constant level, mL/min."""
    t = np.arange(3.0, minutes * 60.0, 3.0)
    vo2 = vo2_ml_per_min * (1 + 0.02 * np.sin(t / 7.0))
    return t, vo2, rer * vo2


def breath_csv_text(header: str = "time_s,vo2_ml_per_min,vco2_ml_per_min", scale: float = 1.0,
                    comments: tuple[str, ...] = ("# body_mass_kg: 70",)) -> str:
    t, vo2, vco2 = breath_rows()
    body = "\n".join(f"{a:.1f},{b * scale:.3f},{c * scale:.3f}" for a, b, c in zip(t, vo2, vco2,
                                                                                   strict=True))
    return "\n".join([*comments, header, body]) + "\n"


def write_breath_xlsx(path: Path) -> Path:
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(["time_s", "vo2_ml_per_min", "vco2_ml_per_min"])
    for row in zip(*breath_rows(), strict=True):
        ws.append([float(x) for x in row])
    wb.save(path)
    return path


class CaseTimeout(Exception):
    """A command ran longer than its case's time limit (a hang, for the contract)."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise `CaseTimeout` in the main thread after `seconds` (Python code only)."""
    def handler(signum, frame):
        raise CaseTimeout(f"no answer within {seconds:g} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def cli(argv, timeout_s: float = 30.0) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of `hipexo argv` run in this process under a time limit."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), time_limit(timeout_s):
        code = main([str(a) for a in argv])
    return code, out.getvalue(), err.getvalue()


def assert_contract(code: int, out: str, err: str, as_json: bool = False) -> None:
    """Exit 0, or exit 2 with one line on stderr; never exit 1 or a traceback."""
    assert "Traceback" not in err + out, err
    assert code in (0, 2), f"exit {code}: {err.strip()}"
    if code == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("hipexo: error: "), err
    if code == 0 and as_json:
        import json

        json.loads(out)
