"""The paper's tuning grids (Mohammadzadeh Gonabadi et al., §3.1) as arrays.

The paper gives the ranges and the chosen values, not every grid point *(choice)*:
- nine series springs from 892 to 30000 N/m, roughly log-spaced, including the chosen 4438;
- Kp from 10 to 110 in steps of 10, plus the chosen 95;
- Ki from 0 to 0.025 in steps of 0.005;
- Kd from 0 to 0.2 in steps of 0.05.
"""

from __future__ import annotations

import numpy as np

from hipexo.config import defaults as D

SWEEP_ORDER = ("stiffness", "kp", "ki", "kd")


def paper_grids() -> dict[str, np.ndarray]:
    """Sweep values per parameter, in the order the paper ran them."""
    lo, hi = D.SPRING_SWEEP_RANGE_N_PER_M
    springs = np.array([lo, 1500.0, 2500.0, 3400.0, D.SPRING_STIFFNESS_N_PER_M, 6500.0,
                        10000.0, 17000.0, hi])
    kp = np.union1d(np.arange(D.KP_SWEEP_RANGE[0], D.KP_SWEEP_RANGE[1] + 1e-9, 10.0), [D.KP])
    ki = np.linspace(D.KI_SWEEP_RANGE[0], D.KI_SWEEP_RANGE[1], 6)
    kd = np.linspace(D.KD_SWEEP_RANGE[0], D.KD_SWEEP_RANGE[1], 5)
    return {"stiffness": springs, "kp": kp, "ki": ki, "kd": kd}
