"""Walking speed relative to the ground under the feet, from foot markers and GRF events.

The individual limb method needs the COM velocity in the frame in which the stance foot is at
rest (`hipexo.analysis.limb_power`: its mean over a stride is the "belt speed"). Foot markers
give it in any lab: over whole strides a foot moves on average with the body, and in mid-stance
it moves with the ground (a treadmill belt, or the floor), so

    speed = mean forward foot velocity over whole strides - median forward foot velocity in
            mid-stance (the middle half of each contact, between heel strike and toe-off).

On a treadmill the first term is ~0 and the second ~-belt speed; overground the second is ~0
and the first the walking speed. Both legs' values are averaged.

`frame_mismatch` flags limb power whose shape says the frame is wrong: analysed in the lab
frame, a treadmill's GRF gets -F_x x belt speed added, which turns collision work positive and
shrinks push-off below rebound (in the right frame push-off is the largest positive burst).
"""

from __future__ import annotations

import numpy as np

from hipexo.errors import InputError


def speed_from_feet(
    t_s: np.ndarray,
    foot_forward_m: dict[str, np.ndarray],
    heel_strikes_s: dict[str, np.ndarray],
    toe_offs_s: dict[str, np.ndarray],
) -> float:
    """Walking speed relative to the ground (m/s); see the module docstring.

    foot_forward_m[leg] : forward position (m) of that leg's foot (mean of its markers) at t_s,
    NaN where occluded. heel_strikes_s / toe_offs_s : contact events from the GRF.
    """
    t = np.asarray(t_s, dtype=float)
    speeds = []
    for leg, x in foot_forward_m.items():
        x = np.asarray(x, dtype=float)
        ok = np.isfinite(x)
        if ok.sum() < 10:
            continue
        v = np.gradient(np.interp(t, t[ok], x[ok]), t)
        v[~ok] = np.nan
        hs = np.asarray(heel_strikes_s[leg], dtype=float)
        to = np.asarray(toe_offs_s[leg], dtype=float)
        whole, stance = [], []
        for a, b in zip(hs[:-1], hs[1:], strict=True):
            sel = (t >= a) & (t < b) & np.isfinite(v)
            if sel.sum() > 5:
                whole.append(np.mean(v[sel]))
            off = to[(to > a) & (to < b)]
            if off.size:
                q = (off[0] - a) / 4.0
                mid = (t >= a + q) & (t <= off[0] - q) & np.isfinite(v)
                if mid.sum() > 3:
                    stance.append(np.median(v[mid]))
        if whole and stance:
            speeds.append(float(np.mean(whole) - np.median(stance)))
    if not speeds:
        raise InputError("foot markers do not cover a whole stride with a stance phase")
    return float(np.mean(speeds))


def frame_mismatch(work_rates_w_per_kg: dict[str, dict[str, float]]) -> bool:
    """True when push-off is below rebound on both legs (see the module docstring)."""
    flags = []
    for rates in work_rates_w_per_kg.values():
        push, rebound = rates.get("push_off"), rates.get("rebound")
        if push is None or rebound is None or not (np.isfinite(push) and np.isfinite(rebound)):
            return False
        flags.append(push < rebound)
    return bool(flags) and all(flags)
