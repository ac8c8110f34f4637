"""Why the study's hip-moment Mag x Tim came out positive before the walker adapted.

    .venv/bin/python scripts/hip_moment_definitions.py

Takes the normative total hip moment (`hipexo.twin.gait_kinetics`), subtracts the desired
exo torque of each grid condition (a walker that does not adapt: biological = total - exo)
and fits Mag x Tim + Mag + 1 by least squares to three definitions of the "mean positive
biological hip extension moment" (SIMULATED, no noise):
  - mean of the positive samples (hipexo and, by its intercept, the paper),
  - positive part averaged over the whole stride,
  - positive part averaged over the normative extension phase (a fixed window).
"""

from __future__ import annotations

import numpy as np

from hipexo.config.defaults import SIMULATED_LABEL
from hipexo.twin.gait_kinetics import hip_moment_nm_per_kg
from hipexo.twin.landscape import _S_PCT, profile_shape


def main() -> int:
    total = hip_moment_nm_per_kg(_S_PCT / 100.0)
    x, ys = [], {"mean of positive samples": [], "positive part / stride": [],
                 "positive part / fixed extension window": []}
    for tim in (21, 28, 35, 42, 49):
        for mag in (0.06, 0.12):
            bio = total - mag * profile_shape(90.0, 17.0, tim)
            ys["mean of positive samples"].append(bio[bio > 0].mean())
            ys["positive part / stride"].append(np.clip(bio, 0, None).mean())
            ys["positive part / fixed extension window"].append(np.clip(bio[total > 0], 0, None).mean())
            x.append([mag * tim, mag, 1.0])
    x = np.array(x)
    print(f"# {SIMULATED_LABEL}")
    print("| definition | Mag x Tim | Mag | intercept |\n|---|---|---|---|")
    for name, y in ys.items():
        c = np.linalg.lstsq(x, np.array(y), rcond=None)[0]
        print(f"| {name} | {c[0]:+.4f} | {c[1]:+.3f} | {c[2]:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
