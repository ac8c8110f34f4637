"""Biomechanics of one 2-minute trial at 1 kHz (the study runs ~120 of them).

Reference, measured in the same run: one zero-lag filter pass over the same six GRF channels,
the irreducible part of the pipeline.
"""

from __future__ import annotations

import numpy as np

from benchmarks.harness import Result, median_time_s


def _trial():
    from hipexo.config.defaults import GRAVITY_M_PER_S2

    t = np.arange(0, 120, 0.001)
    rng = np.random.default_rng(0)
    phase = (t % 1.1) / 1.1
    forces = []
    for offset in (0.0, 0.5):
        p = (phase - offset) % 1.0
        fy = np.where(p < 0.62, 70 * GRAVITY_M_PER_S2 * 1.1 * np.clip(np.sin(np.pi * p / 0.62), 0, None) ** 0.6, 0.0)
        fx = np.where(p < 0.62, -0.2 * fy * np.cos(np.pi * p / 0.62), 0.0)
        forces.append(np.column_stack([fx, fy, np.zeros_like(t)]) + rng.normal(0, 1.0, (len(t), 3)))
    return t, forces[0], forces[1]


def run() -> list[Result]:
    from hipexo.analysis.biomech import analyse_trial
    from hipexo.analysis.filtering import lowpass

    t, fr, fl = _trial()
    both = np.column_stack([fr, fl])
    reference = median_time_s(lambda: lowpass(both, 1000.0), repeat=5)
    value = median_time_s(lambda: analyse_trial(t, fr, fl, belt_speed_m_per_s=1.25), repeat=5)
    return [Result("biomech: analyse_trial, 120 s at 1 kHz", value * 1e3, "ms", reference * 1e3,
                   "6-channel filtfilt", "< 1000 ms", value < 1.0)]
