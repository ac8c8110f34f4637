"""The extension-torque profile over the stride: raised-cosine rise and fall (DESIGN §4).

With phase u = (s - onset) mod 100, rise R = (peak - onset) mod 100, fall
F = (end - peak) mod 100 and peak torque M (Nm):

    tau = M/2 (1 - cos(pi u / R))          for u < R
    tau = M/2 (1 + cos(pi (u - R) / F))    for R <= u < R + F
    tau = 0                                otherwise

so tau(onset) = 0, tau(peak) = M, tau(end) = 0, with zero slope at all three (C1-continuous).
The paper's onset 90 % and peak 17 % give R = 27; end timings 21-49 % give F = 4-32.

Example
-------
>>> round(profile_torque(17.0, 90.0, 17.0, 44.6, 7.183), 3)
7.183
"""

from __future__ import annotations

import math

from numba import njit


def profile_spans(onset_pct: float, peak_pct: float, end_pct: float) -> tuple[float, float]:
    """(rise R, fall F) in % of stride; raises ValueError unless R > 0, F > 0, R + F < 100."""
    for name, v in (("onset", onset_pct), ("peak", peak_pct), ("end", end_pct)):
        if not (math.isfinite(v) and 0.0 <= v <= 100.0):
            raise ValueError(f"{name} must be a stride percentage in 0-100, got {v}")
    rise = (peak_pct - onset_pct) % 100.0
    fall = (end_pct - peak_pct) % 100.0
    if rise <= 0.0:
        raise ValueError(f"rise (peak - onset) mod 100 must be > 0, got {rise:g}")
    if fall <= 0.0:
        raise ValueError(f"fall (end - peak) mod 100 must be > 0, got {fall:g}")
    if rise + fall >= 100.0:
        raise ValueError(f"rise + fall must be < 100 % of the stride, got {rise + fall:g}")
    return rise, fall


@njit(cache=True, error_model="numpy", inline="always")
def mod100(x: float) -> float:
    """`x % 100.0` (Python's: result in [0, 100), NaN stays NaN), bit for bit.

    For |x| < 100, fmod(x, 100) is x itself, so Python's rule reduces to one add for x < 0
    (and +0.0 for either zero); only other x pay for the fmod call (~12 ns, the largest part
    of the tick's profile evaluation, which needs three of them).
    """
    if -100.0 < x < 100.0:
        if x < 0.0:
            return x + 100.0
        return x if x != 0.0 else 0.0
    return x % 100.0


@njit(cache=True, error_model="numpy")
def profile_torque(s_pct: float, onset_pct: float, peak_pct: float, end_pct: float, peak_nm: float) -> float:
    """Desired extension torque (Nm) at stride phase `s_pct` (%); parameters pre-validated."""
    rise = mod100(peak_pct - onset_pct)
    fall = mod100(end_pct - peak_pct)
    u = mod100(s_pct - onset_pct)
    if u < rise:
        return 0.5 * peak_nm * (1.0 - math.cos(math.pi * u / rise))
    if u < rise + fall:
        return 0.5 * peak_nm * (1.0 + math.cos(math.pi * (u - rise) / fall))
    return 0.0

