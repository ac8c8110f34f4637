"""Simulated treadmill walking: hip angles and belt vertical GRFs for both legs (SIMULATED).

Hip flexion angle over the stride follows a smooth periodic curve through normative points
(Winter 1991): ~+25 deg at heel strike, falling through stance to ~-15 deg near 50 %, rising
in swing to a ~+28 deg peak near 87 % and back to heel strike. It is a periodic cubic spline
(C2, so velocities and accelerations are continuous) scaled by the config's heel-strike and
peak-extension angles.

Stride durations vary stride to stride (normal, CV 2 %, Hausdorff 2005); the left heel strike
falls half a stride after the right. Each belt's vertical GRF is a double hump (peaks ~1.15
body weight, mid-stance valley ~0.83) over the stance fraction (62 %, Perry 1992) of the
stride that starts at its heel strike, zero in swing, plus white noise; it is scaled so that
the two belts' mean over a stride equals body weight (vertical momentum balance). Body weight
includes the exoskeleton mass. The GRF rises steeply (50 N ~5 ms after contact), as at a real heel strike.

Everything is vectorised numpy; `heel_strikes_s` are the true contact times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.interpolate import CubicSpline

from hipexo.config.defaults import GRAVITY_M_PER_S2
from hipexo.twin.config import TwinConfig

# Normalised hip-angle shape g(p): 1 = heel-strike flexion, 0 = peak extension [Winter 1991].
_SHAPE_PCT = np.array([0.0, 15.0, 30.0, 50.0, 62.0, 75.0, 87.0, 100.0]) / 100.0
_SHAPE_G = np.array([1.0, 0.80, 0.45, 0.0, 0.225, 0.725, 1.075, 1.0])
_HIP_SHAPE = CubicSpline(_SHAPE_PCT, _SHAPE_G, bc_type="periodic")


def _grf_raw(s: np.ndarray) -> np.ndarray:
    return np.sin(np.pi * s) ** 0.6 * (0.88 - 0.22 * np.cos(4.0 * np.pi * s))


_GRF_RAW_MEAN = float(_grf_raw(np.linspace(0.0, 1.0, 200001)).mean())


def grf_shape(s: np.ndarray) -> np.ndarray:
    """Vertical GRF shape over stance at stance fraction `s` in [0, 1], unit mean over stance.

    Double hump (peaks at ~25 % and ~75 % of stance, valley ~0.73 x peak at mid-stance) with a
    steep rise at contact.
    """
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return _lookup(_GRF_TABLE, s)


# Lookup tables (linear interpolation between 8193 points: error < 1e-6 of the range), ~20x
# faster than evaluating the spline and the powers sample by sample.
_TABLE_X = np.linspace(0.0, 1.0, 8193)
_HIP_TABLE = _HIP_SHAPE(_TABLE_X)
_GRF_TABLE = _grf_raw(_TABLE_X) / _GRF_RAW_MEAN


def _lookup(table: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linear interpolation of `table` (uniform on [0, 1]) at `x` in [0, 1]."""
    pos = x * (table.size - 1)
    i = np.minimum(pos.astype(np.intp), table.size - 2)
    frac = pos - i
    return table[i] + frac * (table[i + 1] - table[i])


def hip_angle_deg(p: np.ndarray, flexion_hs_deg: float = 25.0, extension_deg: float = -15.0) -> np.ndarray:
    """Hip flexion angle (deg) at stride fraction `p` (0 = heel strike, periodic)."""
    g = _lookup(_HIP_TABLE, np.mod(np.asarray(p, dtype=float), 1.0))
    return extension_deg + (flexion_hs_deg - extension_deg) * g


@dataclass
class Walking:
    """One simulated walking trial sampled at the control rate. Arrays are (n, 2) = (r, l)."""

    t_s: np.ndarray
    hip_angle_rad: np.ndarray
    grf_vertical_n: np.ndarray
    heel_strikes_s: dict[str, np.ndarray]
    stride_times_s: np.ndarray
    simulated: bool = True


def _phase(t: np.ndarray, hs: np.ndarray) -> np.ndarray:
    """Stride fraction at times `t` given heel strikes `hs` that bracket all of `t`."""
    i = np.searchsorted(hs, t, side="right") - 1
    return (t - hs[i]) / (hs[i + 1] - hs[i])


def stride_sequence(duration_s: float, cfg: TwinConfig, rng: np.random.Generator):
    """(right heel strikes, left heel strikes, stride durations), s, covering [0, duration_s].

    The first right heel strike lies 2-3 strides before t = 0 so every sample is inside a
    stride; durations are normal around the stride time (CV from `cfg`), clipped at +-30 %.
    """
    period = cfg.stride_time_s
    n_strides = int(np.ceil(duration_s / period * 1.3)) + 6
    durations = period * (1.0 + cfg.stride_time_cv * rng.standard_normal(n_strides))
    durations = np.clip(durations, 0.7 * period, 1.3 * period)
    hs_r = rng.uniform(-period, 0.0) - 2.0 * period + np.concatenate([[0.0], np.cumsum(durations)])
    hs_l = hs_r[:-1] + 0.5 * durations
    return hs_r, hs_l, durations


@njit(cache=True, error_model="numpy")
def _table_at(table: np.ndarray, x: float) -> float:
    pos = x * (table.size - 1)
    i = min(int(pos), table.size - 2)
    return table[i] + (pos - i) * (table[i + 1] - table[i])


@njit(cache=True, error_model="numpy")
def _fill_leg(t, hs, hip_table, grf_table, lo_deg, hi_deg, stance, scale, angle, grf, col):
    """One leg's angle and GRF at sorted times `t` (a single pass; `_lookup` arithmetic)."""
    j = 0
    while j + 2 < hs.size and hs[j + 1] <= t[0]:
        j += 1
    for k in range(t.size):
        while j + 2 < hs.size and t[k] >= hs[j + 1]:
            j += 1
        p = (t[k] - hs[j]) / (hs[j + 1] - hs[j])
        g = _table_at(hip_table, p)
        angle[k, col] = (lo_deg + (hi_deg - lo_deg) * g) * (np.pi / 180.0)
        grf[k, col] = scale * _table_at(grf_table, p / stance) if p < stance else 0.0


def walking_at(
    t_s: np.ndarray,
    hs_r: np.ndarray,
    hs_l: np.ndarray,
    mass_kg: float,
    cfg: TwinConfig,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """(hip angle rad, vertical GRF N), each (n, 2), at times `t_s` inside the strides.

    Sorted times (a trial, a device chunk) take a compiled single pass; others the vectorised
    numpy path, with the same arithmetic.
    """
    t = np.asarray(t_s, dtype=float)
    weight_n = (mass_kg + cfg.exo_mass_kg) * GRAVITY_M_PER_S2
    angle = np.empty((t.size, 2))
    grf = np.empty((t.size, 2))
    lo, hi = cfg.hip_extension_peak_deg, cfg.hip_flexion_at_hs_deg
    # steady walking: the two legs' GRFs average to body weight over a stride (vertical
    # momentum balance), so each stance carries weight / (2 x stance fraction) on average
    scale = weight_n / (2.0 * cfg.stance_fraction)
    ordered = t.size > 0 and bool(np.all(t[1:] >= t[:-1]))
    for j, hs in enumerate((hs_r, hs_l)):
        if ordered:
            _fill_leg(t, np.asarray(hs, dtype=float), _HIP_TABLE, _GRF_TABLE, float(lo), float(hi),
                      float(cfg.stance_fraction), float(scale), angle, grf, j)
            continue
        p = _phase(t, hs)  # in [0, 1)
        g = _lookup(_HIP_TABLE, p)
        angle[:, j] = np.deg2rad(lo + (hi - lo) * g)
        grf[:, j] = np.where(p < cfg.stance_fraction, scale * grf_shape(p / cfg.stance_fraction), 0.0)
    noise = rng.standard_normal(grf.shape)
    noise *= cfg.grf_noise_n  # in place: the same numbers as grf + sd x N(0, 1)
    grf += noise
    return angle, grf


def generate_walking(
    duration_s: float,
    mass_kg: float,
    seed: int = 0,
    cfg: TwinConfig | None = None,
) -> Walking:
    """Simulate `duration_s` of steady walking for a `mass_kg` walker (SIMULATED data).

    Example
    -------
    >>> w = generate_walking(5.0, 65.3, seed=1)
    >>> w.t_s.shape, w.hip_angle_rad.shape, len(w.heel_strikes_s["r"]) >= 4
    ((5000,), (5000, 2), True)
    """
    cfg = cfg or TwinConfig()
    if not (duration_s > 0 and np.isfinite(duration_s)):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s}")
    rng = np.random.default_rng(seed)
    n = int(round(duration_s / cfg.dt_s))
    t = np.arange(n) * cfg.dt_s
    hs_r, hs_l, durations = stride_sequence(duration_s, cfg, rng)
    angle, grf = walking_at(t, hs_r, hs_l, mass_kg, cfg, rng)
    inside = {k: hs[(hs >= 0.0) & (hs <= t[-1])] for k, hs in (("r", hs_r), ("l", hs_l))}
    return Walking(t_s=t, hip_angle_rad=angle, grf_vertical_n=grf, heel_strikes_s=inside,
                   stride_times_s=durations)
