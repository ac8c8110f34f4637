"""Start-up: `hipexo --help` and `hipexo biomech` on a 2.5-s, 600-Hz trial, in subprocesses.

Goals (issue 14): --help under 0.3 s, biomech under 1 s wall. References in the same run: a bare
`python -c pass` (interpreter start) and `python -c "import numpy, scipy.signal"` (the least
the analysis imports). Best of 5 runs each, so that other load on the machine counts least.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from benchmarks.harness import Result
from benchmarks.procs import BIN, best_of


def short_trial(path: Path) -> Path:
    """A 2.5-s, 600-Hz two-belt GRF .mot (columns r_vx.. l_vz)."""
    from hipexo.io.opensim_files import write_table

    t = np.arange(0, 2.5, 1 / 600)
    rng = np.random.default_rng(0)
    cols, data = ["time"], [t]
    for leg, offset in (("r", 0.0), ("l", 0.5)):
        p = ((t % 1.1) / 1.1 - offset) % 1.0
        fy = np.where(p < 0.62, 700 * np.clip(np.sin(np.pi * p / 0.62), 0, None) ** 0.6, 0.0)
        fx = np.where(p < 0.62, -0.2 * fy * np.cos(np.pi * p / 0.62), 0.0)
        for axis, v in zip("xyz", (fx, fy, np.zeros_like(t)), strict=True):
            cols.append(f"{leg}_v{axis}")
            data.append(v + rng.normal(0, 1.0, t.size))
    return write_table(path, cols, np.column_stack(data))


def run() -> list[Result]:
    py = sys.executable
    bare = best_of([py, "-c", "pass"])
    imports = best_of([py, "-c", "import numpy, scipy.signal"])
    helps = best_of([str(BIN / "hipexo"), "--help"])
    with tempfile.TemporaryDirectory() as tmp:
        grf = short_trial(Path(tmp) / "short.mot")
        bio = best_of([str(BIN / "hipexo"), "biomech", "--grf", str(grf), "--right", "r_v",
                       "--left", "l_v", "--out", str(Path(tmp) / "out"), "--json"])
    assert helps.returncode == 0 and bio.returncode == 0
    return [
        Result("start-up: hipexo --help, wall", helps.wall_s, "s", bare.wall_s,
               "python -c pass", "< 0.3 s", helps.wall_s < 0.3),
        Result("start-up: hipexo --help, user+sys", helps.cpu_s, "s", bare.cpu_s,
               "python -c pass", "", None),
        Result("start-up: hipexo biomech 2.5 s @ 600 Hz, wall", bio.wall_s, "s", imports.wall_s,
               "import numpy, scipy.signal", "< 1 s", bio.wall_s < 1.0),
        Result("start-up: hipexo biomech 2.5 s @ 600 Hz, user+sys", bio.cpu_s, "s",
               imports.cpu_s, "import numpy, scipy.signal", "", None),
    ]
