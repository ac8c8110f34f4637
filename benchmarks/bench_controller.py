"""Cost of one bilateral controller tick (stride phase, profile, force, safety, PID).

Measured two ways: called from Python as the real-time loop does (`Controller.tick` with numpy
inputs), and inside a compiled loop as the twin does. Reference, measured in the same run: one
trivial numpy ufunc call on the same (2,) arrays (`np.add(a, b, out=c)`), the floor of any
per-tick call from Python.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.harness import Result, median_time_s

N_CALLS = 20000


def run() -> list[Result]:
    from hipexo.control.controller import Controller

    c = Controller()
    grf = np.array([600.0, 0.0])
    force = np.array([20.0, 22.0])
    angle = np.array([0.1, -0.2])
    state = {"k": 0}

    def ticks():
        k0 = state["k"]
        for k in range(k0, k0 + N_CALLS):
            c.tick(k * 1e-3, grf, force, angle, k, False, k * 1e-3)
        state["k"] = k0 + N_CALLS

    a, b, out = np.ones(2), np.ones(2), np.empty(2)

    def numpy_calls():
        for _ in range(N_CALLS):
            np.add(a, b, out=out)

    tick_s = median_time_s(ticks, repeat=7) / N_CALLS
    ref_s = median_time_s(numpy_calls, repeat=7) / N_CALLS
    results = [
        Result("controller: tick both legs, from Python", tick_s * 1e6, "us", ref_s * 1e6,
               "np.add on (2,)", "<= 10 us", tick_s <= 10e-6),
    ]
    compiled = _compiled_tick_s()
    results.append(Result("controller: tick both legs, compiled loop", compiled * 1e9, "ns",
                          ref_s * 1e9, "np.add on (2,)", "(twin engine)", None))
    return results


def _compiled_tick_s() -> float:
    """Per-tick cost of `controller_tick` in a compiled loop over 60 s of walking."""
    from numba import njit

    from hipexo.control import state as S
    from hipexo.control.config import ControllerConfig
    from hipexo.control.controller import controller_tick
    from hipexo.twin.config import TwinConfig
    from hipexo.twin.walking import generate_walking

    @njit
    def controller_only_loop(t, grf, theta, params, legs, shared, out):
        force = np.full(2, 20.0)
        for k in range(t.shape[0]):
            controller_tick(t[k], grf[k], force, theta[k], k, False, t[k], params, legs, shared, out)
            force[0] = out[0, S.O_DES_FORCE]  # ideal sensor: the force follows the command
            force[1] = out[1, S.O_DES_FORCE]

    w = generate_walking(60.0, 65.3, 0, TwinConfig())
    params = ControllerConfig().to_params()

    def once():
        legs, shared, out = S.new_state()
        controller_only_loop(w.t_s, w.grf_vertical_n, w.hip_angle_rad, params, legs, shared, out)

    once()
    times = []
    for _ in range(7):
        t0 = time.perf_counter()
        once()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)) / w.t_s.size
