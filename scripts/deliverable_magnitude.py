"""Largest peak the twin delivers, per body mass and profile: the LANDSCAPE_BOUNDS magnitude.

    .venv/bin/python scripts/deliverable_magnitude.py

Runs the controller on the calibrated twin for 20 s per case and prints the delivered peak of
the stride-averaged actual torque (Nm/kg), its end timing and fuse trips (SIMULATED). The
300 N fuse through the 0.10 m lever is checked first (the controller refuses a peak above it).
"""

from __future__ import annotations

from hipexo.config.defaults import LEVER_ARM_M, SIMULATED_LABEL, SOFTWARE_FUSE_N
from hipexo.control.config import ControllerConfig, ProfileParams
from hipexo.twin.config import TwinConfig
from hipexo.twin.trial import run_trial


def main() -> int:
    print(f"# {SIMULATED_LABEL}")
    print("mass_kg, onset, peak, end, desired_nm_per_kg, delivered_nm_per_kg, delivered_end_pct, fuse_trips")
    for mass in (65.3, 91.5):
        fuse_limit = SOFTWARE_FUSE_N * LEVER_ARM_M / mass
        for prof in ((90.0, 17.0, 44.6), (80.0, 22.0, 60.0)):
            for mag in (0.12, 0.2, 0.25, 0.3, 0.35, 0.4):
                if mag >= fuse_limit:
                    print(f"{mass}, {prof[0]}, {prof[1]}, {prof[2]}, {mag}, above the fuse "
                          f"({fuse_limit:.3f} Nm/kg)")
                    continue
                pp = ProfileParams(onset_pct=prof[0], peak_pct=prof[1], end_pct=prof[2],
                                   magnitude_nm_per_kg=mag)
                m = run_trial(ControllerConfig(profile=pp, body_mass_kg=mass), TwinConfig(), 20.0,
                              1).metrics
                print(f"{mass}, {prof[0]}, {prof[1]}, {prof[2]}, {mag}, "
                      f"{m['actual_peak_magnitude_nm_per_kg']:.3f}, {m['actual_end_timing_pct']:.1f}, "
                      f"{m['fuse_trips']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
