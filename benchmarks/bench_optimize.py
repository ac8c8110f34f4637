"""The optimiser benchmark of issue 11: 10 virtual participants x 3 seeds x 30 min of walking
with CMA-ES, Bayesian optimisation, the paper's grid (ten 4-min conditions) and random search,
every run in parallel on this machine's cores. Goal: under 2 minutes on 2 cores. Reference:
the simulated walking time of all runs, so the ratio is the wall time per simulated second
(1 / speed-up over real time); the second line is that speed-up.
"""

from __future__ import annotations

from benchmarks.harness import Result


def run() -> list[Result]:
    from hipexo.optimize.benchmark import run_benchmark, tasks_for

    result = run_benchmark(tasks_for(10, 3, ["cma", "bo", "grid", "random"], 1800.0))
    wall, walked = result["wall_s"], result["simulated_walking_s"]
    return [
        Result("optimiser benchmark, 10 x 3 x 4 optimisers", wall, "s", reference=walked,
               reference_name="simulated walking time (s)", goal="goal < 120 s",
               passed=wall < 120.0),
        Result("optimiser benchmark: simulated / wall time", walked / wall, "x"),
    ]
