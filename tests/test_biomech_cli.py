"""`hipexo biomech` end to end on synthetic files whose answers are known in closed form."""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from hipexo.cli import main
from hipexo.commands.common import SIMULATED_LABEL
from hipexo.io.c3d import write_c3d
from hipexo.io.external_loads import ExternalForceSpec, ExternalLoadsSpec, write_external_loads
from hipexo.io.logfile import write_log
from hipexo.io.opensim_files import write_table


def _gait():
    if "synthetic_gait" not in sys.modules:
        path = Path(__file__).parent / "analysis" / "synthetic_gait.py"
        spec = importlib.util.spec_from_file_location("synthetic_gait", path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        sys.modules["synthetic_gait"] = module
    return sys.modules["synthetic_gait"]


g = _gait()
T_S = np.arange(0, 10 * g.T, 0.001)
F_R, F_L = g.leg_forces(T_S)
MOMENT = -40.0 * np.sin(2 * np.pi * T_S / g.T)  # hip_flexion moment, flexion positive, N m
EXO_N = 50.0 * (1 - np.cos(2 * np.pi * T_S / g.T))  # load-cell force, N


def _files(d: Path):
    cols = ["time"] + [f"R_v{a}" for a in "xyz"] + [f"L_v{a}" for a in "xyz"]
    grf = write_table(d / "grf.mot", cols, np.column_stack([T_S, F_R, F_L]))
    loads = write_external_loads(d / "loads.xml", ExternalLoadsSpec(
        forces=(ExternalForceSpec("right", "calcn_r", "R_v"), ExternalForceSpec("left", "calcn_l", "L_v")),
        datafile="grf.mot"))
    t_id = T_S[::10]  # inverse dynamics at the motion-capture rate
    moments = write_table(d / "id.sto", ["time", "hip_flexion_r_moment", "hip_flexion_l_moment"],
                          np.column_stack([t_id, MOMENT[::10], MOMENT[::10]]))
    exo = d / "exo.csv"
    exo.write_text("time_s,measured_force_n_r,measured_force_n_l\n"
                   + "\n".join(f"{t:.4f},{f:.8g},{f:.8g}" for t, f in zip(T_S, EXO_N, strict=True)))
    return grf, loads, moments, exo


def _run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _analytic_rates(power, start):
    grid = np.linspace(start + 1e-7, start + g.T - 1e-7, 20001)
    p = power(grid)
    idx = np.flatnonzero(np.sign(p[1:]) != np.sign(p[:-1]))
    edges = [start] + [brentq(lambda x: power(np.array([x]))[0], grid[i], grid[i + 1]) for i in idx] + [start + g.T]
    lobes = [quad(lambda x: power(np.array([x]))[0], a, b, limit=200)[0] for a, b in zip(edges[:-1], edges[1:], strict=True)]
    lobes = [w for w in lobes if abs(w) > 1e-9]
    return dict(zip(("collision", "rebound", "preload", "push_off"), np.array(lobes) / g.T / g.M, strict=True))


def test_mot_external_loads_moments_and_exo_force(tmp_path, capsys):
    grf, loads, moments, exo = _files(tmp_path)
    code, out, err = _run(["biomech", "--grf", str(grf), "--external-loads", str(loads), "--moments", str(moments),
                           "--exo-force", str(exo), "--belt-speed", str(g.V0), "--cutoff", "100",
                           "--exo-mass", "0",  # the synthetic walker's plates carry no exo mass
                           "--plot", "--json", "--out", str(tmp_path / "out")], capsys)
    assert code == 0, err
    res = json.loads(out)
    for key in ("strides", "heel_strikes_s", "outlier_strides", "stride_time_s", "hip_bio_moment_mean_nm_per_kg",
                "work_rate_w_per_kg"):
        assert key in res
    assert res["strides"] == {"r": 9, "l": 9} and res["outlier_strides"] == {"r": [], "l": []}
    np.testing.assert_allclose(np.diff(res["heel_strikes_s"]["r"]), g.T, atol=1e-9)
    assert res["stride_time_s"] == pytest.approx(g.T, abs=1e-9)
    assert res["mass_kg"] == pytest.approx(g.M, rel=1e-4)  # mean vertical GRF / g
    for leg, power, start in (("r", g.right_power, 0.0), ("l", g.left_power, 0.5 * g.T)):
        truth = _analytic_rates(power, start)
        for burst, value in truth.items():
            assert res["work_rate_w_per_kg"][leg][burst] == pytest.approx(value, rel=0.01)
    # Biological extension moment = 40 sin(w t) - 0.1 x 50 (1 - cos(w t)), mean of its positive part.
    # (both legs carry the same moment file; their strides start at different phases)
    per_leg = {}
    for leg in ("r", "l"):
        phase = (np.asarray(res["heel_strikes_s"][leg][:-1])[:, None] + g.T * np.linspace(0, 1, 101)) / g.T
        bio = 40 * np.sin(2 * np.pi * phase) - 5 * (1 - np.cos(2 * np.pi * phase))
        per_leg[leg] = np.mean([b[b > 0].mean() for b in bio]) / g.M
        assert res["hip_bio_moment_mean_nm_per_kg_per_leg"][leg] == pytest.approx(per_leg[leg], rel=1e-3)
    assert res["hip_bio_moment_mean_nm_per_kg"] == pytest.approx(np.mean(list(per_leg.values())), rel=1e-3)
    assert Path(res["plot"]).stat().st_size > 10_000
    assert (tmp_path / "out" / "strides.csv").read_text().count("\n") == 19  # header + 2 x 9


def test_simulated_log_and_c3d(tmp_path, capsys):
    sig = {"t_s": T_S, "grf_vertical_n_r": F_R[:, 1], "grf_vertical_n_l": F_L[:, 1],
           "measured_force_n_r": EXO_N, "measured_force_n_l": EXO_N}
    log = write_log(tmp_path / "trial.h5", sig, simulated=True)
    code, out, err = _run(["biomech", "--grf", str(log), "--mass", "65", "--json", "--out", str(tmp_path / "a")], capsys)
    assert code == 0, err
    res = json.loads(out)
    assert res["simulated"] is True and res["label"] == SIMULATED_LABEL
    assert res["grf_components"] == "vertical" and res["mass_kg"] == 65
    assert res["system_mass_from_grf_kg"] == pytest.approx(g.M, rel=1e-3)
    assert "data" in (tmp_path / "a" / "strides.csv").read_text().splitlines()[0]
    # no figure unless asked (--plot): matplotlib's import would double a short run
    assert res["plot"] is None and not (tmp_path / "a" / "stride_curves.png").exists()
    # The same forces as force on two plates in a z-up lab.
    basis = np.column_stack([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    analogs = np.zeros((len(T_S), 12))
    analogs[:, 0:3], analogs[:, 6:9] = -(F_R @ basis.T), -(F_L @ basis.T)
    c3d = write_c3d(tmp_path / "t.c3d", point_rate_hz=100, marker_labels=["A"], markers=np.zeros((len(T_S) // 10, 1, 3)),
                    analog_rate_hz=1000, analog_labels=[f"C{i}" for i in range(12)], analogs=analogs,
                    platform_channels=[(1, 2, 3, 4, 5, 6), (7, 8, 9, 10, 11, 12)])
    code, out, err = _run(["biomech", "--grf", str(c3d), "--right", "1", "--left", "2", "--belt-speed", str(g.V0),
                           "--cutoff", "100", "--json", "--out", str(tmp_path / "b")], capsys)
    assert code == 0, err
    truth = _analytic_rates(g.right_power, 0.0)
    assert json.loads(out)["work_rate_w_per_kg"]["r"]["push_off"] == pytest.approx(truth["push_off"], rel=0.01)


def _bad(tmp_path):
    grf, loads, moments, exo = _files(tmp_path)
    base = ["biomech", "--grf", str(grf), "--external-loads", str(loads), "--out", str(tmp_path / "o")]
    short = tmp_path / "short.mot"
    short.write_text(grf.read_text().replace("\n0.001\t", "\n0.001\t1\t", 1).replace("nRows=", "x=", 1))
    still = write_table(tmp_path / "still.mot", ["time", "R_vx", "R_vy", "R_vz", "L_vx", "L_vy", "L_vz"],
                        np.column_stack([T_S, 0 * T_S, 700 + 0 * T_S, 0 * T_S, 0 * T_S, 50 + 0 * T_S, 0 * T_S]))
    holes = tmp_path / "holes.csv"
    holes.write_text("time_s,measured_force_n_r,measured_force_n_l\n"  # left column one value short
                     + "\n".join(f"{t:.3f},1,{'' if i == 20 else 1}" for i, t in enumerate(T_S[:500])))
    (tmp_path / "garbage.c3d").write_bytes(b"\x00\x01garbage" * 100)
    (tmp_path / "bad.xml").write_text("<ExternalLoads><objects>")
    (tmp_path / "noend.sto").write_text("version=1\ntime\thip_flexion_r_moment\n0\t1\n")
    plates = write_table(tmp_path / "plates.mot", ["time"] + [f"FP{k}_v{a}" for k in (1, 2) for a in "xyz"],
                         np.column_stack([T_S, F_R, F_L]))  # plate numbers only: ambiguous
    return {
        "missing columns": base[:3] + ["--right", "X_v", "--left", "L_v"],
        "missing moment column": base + ["--moments", str(grf)],
        "unequal row": ["biomech", "--grf", str(short), "--right", "R_v", "--left", "L_v"],
        "nan exo force": base + ["--moments", str(moments), "--exo-force", str(holes)],
        "no heel strike": ["biomech", "--grf", str(still), "--right", "R_v", "--left", "L_v"],
        "malformed sto": base + ["--moments", str(tmp_path / "noend.sto")],
        "malformed c3d": ["biomech", "--grf", str(tmp_path / "garbage.c3d"), "--right", "1", "--left", "2"],
        "malformed xml": base[:3] + ["--external-loads", str(tmp_path / "bad.xml")],
        "one leg flag": base[:3] + ["--right", "R_v"],
        "no such file": ["biomech", "--grf", str(tmp_path / "none.mot"), "--right", "a", "--left", "b"],
        "bad mass": base + ["--mass", "-3"],
        "nan belt speed": base + ["--belt-speed", "nan"],
        "no leg assignment": ["biomech", "--grf", str(plates)],
    }


def test_bad_inputs_exit_2_with_one_line(tmp_path, capsys):
    for name, argv in _bad(tmp_path).items():
        code, out, err = _run(argv + ["--json"], capsys)
        assert code == 2, f"{name}: exit {code}, {err}"
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("hipexo: error:"), f"{name}: {err!r}"
        assert out == "", name
