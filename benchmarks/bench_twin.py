"""Twin speed: one bilateral 60 s trial (walking, 60 000 controller + physics ticks, metrics).

Reported in multiples of real time, end to end (`run_trial`: walking generation, sensor
streams, the compiled loop, signals and tracking metrics) and for the compiled loop alone.
Reference, measured in the same run: one vectorised numpy pass that evaluates the walking's
hip-angle curve for both legs (`generate_walking`), the cheapest thing a trial must do.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.harness import Result, median_time_s

DURATION_S = 60.0


def run() -> list[Result]:
    from hipexo.twin import trial as T
    from hipexo.twin.config import TwinConfig
    from hipexo.twin.walking import generate_walking

    T.run_trial(duration_s=DURATION_S)  # JIT / cache load
    total_s = median_time_s(lambda: T.run_trial(duration_s=DURATION_S), repeat=9)
    ref_s = median_time_s(lambda: generate_walking(DURATION_S, 65.3, 0, TwinConfig()), repeat=9)
    loop_s = _loop_only_s(T)
    speed = DURATION_S / total_s
    return [
        Result("twin: 60 s bilateral trial, end to end", speed, "x real", DURATION_S / ref_s,
               "walking generation", ">= 10000x (floor 6000x)", speed >= 6000),
        Result("twin: 60 s trial, compiled loop only", DURATION_S / loop_s, "x real",
               DURATION_S / ref_s, "walking generation", "", None),
        Result("twin: 60 s trial, end to end wall time", total_s * 1e3, "ms", ref_s * 1e3,
               "walking generation", "< 10 ms (floor)", total_s < 0.010),
    ]


def _loop_only_s(T) -> float:
    from hipexo.control import state as S
    from hipexo.control.config import ControllerConfig
    from hipexo.twin import actuator as A
    from hipexo.twin.config import TwinConfig
    from hipexo.twin.faults import sensor_streams
    from hipexo.twin.walking import generate_walking

    tc, cc = TwinConfig(), ControllerConfig()
    w = generate_walking(DURATION_S, cc.body_mass_kg, 0, tc)
    st = sensor_streams(w, tc, np.random.default_rng(1))
    act_p = A.actuator_params(tc)
    params = cc.to_params()
    times = []
    for _ in range(9):
        legs, shared, out = S.new_state()
        act_s, delay = A.new_actuator(act_p, w.hip_angle_rad[0], np.full(2, 20.0))
        rec = np.empty((S.N_OUT + T.N_DIAG, 2, w.t_s.size))
        t0 = time.perf_counter()
        T.simulate(w.t_s, st.grf_vertical_n, w.hip_angle_rad, st.load_cell_add_n, st.sample_id,
                   st.remote_stop, st.heartbeat_t_s, params, legs, shared, out, act_p, act_s,
                   delay, rec)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
