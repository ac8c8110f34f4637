"""GRF per leg from .mot + ExternalLoads, column prefixes, hipexo logs; and their bad inputs."""

import numpy as np
import pytest

from hipexo.errors import InputError
from hipexo.io.external_loads import ExternalForceSpec, ExternalLoadsSpec, write_external_loads
from hipexo.io.grf import load_grf, load_leg_signal
from hipexo.io.logfile import write_log
from hipexo.io.opensim_files import write_table

T = np.arange(0, 2, 0.001)
FR = np.column_stack([np.sin(T), 700 + 100 * np.cos(T), 0.1 * T])
FL = np.column_stack([np.cos(T), 650 - 50 * np.sin(T), -0.2 * T])


def _mot(tmp_path, rows=None):
    cols = ["time"] + [f"ground_force_v{a}" for a in "xyz"] + [f"1_ground_force_v{a}" for a in "xyz"]
    cols += ["ground_force_px", "1_ground_force_px"]
    data = np.column_stack([T, FR, FL, np.zeros((len(T), 2))])
    return write_table(tmp_path / "grf.mot", cols, data if rows is None else data[rows])


def _loads(tmp_path, right_body="calcn_r"):
    spec = ExternalLoadsSpec(forces=(
        ExternalForceSpec("left", "calcn_l", "1_ground_force_v", "1_ground_force_p"),
        ExternalForceSpec("right", right_body, "ground_force_v", "ground_force_p"),
    ), datafile="grf.mot")
    return write_external_loads(tmp_path / "loads.xml", spec)


def test_mot_with_external_loads_and_with_prefixes(tmp_path):
    mot = _mot(tmp_path)
    a = load_grf(mot, external_loads=_loads(tmp_path))
    b = load_grf(mot, right="ground_force_v", left="1_ground_force_v")
    for trial in (a, b):
        np.testing.assert_allclose(trial.force_n["r"], FR, rtol=1e-11)
        np.testing.assert_allclose(trial.force_n["l"], FL, rtol=1e-11)
        assert trial.components == "3d" and trial.sample_rate_hz == pytest.approx(1000.0)


def test_hipexo_log_gives_vertical_and_keeps_other_signals(tmp_path):
    path = write_log(tmp_path / "trial.h5", {"t_s": T, "grf_vertical_n_r": FR[:, 1], "grf_vertical_n_l": FL[:, 1],
                                              "measured_force_n_r": T * 0 + 5.0}, simulated=True)
    trial = load_grf(path)
    assert trial.simulated and trial.components == "vertical"
    np.testing.assert_array_equal(trial.force_n["r"][:, 1], FR[:, 1])
    assert np.all(trial.force_n["l"][:, [0, 2]] == 0)
    assert "measured_force_n_r" in trial.signals
    fore = write_log(tmp_path / "fore.h5", {"t_s": T, "grf_vertical_n_r": FR[:, 1], "grf_vertical_n_l": FL[:, 1],
                                             "grf_fore_aft_n_r": FR[:, 0], "grf_fore_aft_n_l": FL[:, 0]},
                     simulated=True)
    trial = load_grf(fore)
    assert trial.components == "vertical+fore-aft"
    np.testing.assert_array_equal(trial.force_n["l"][:, 0], FL[:, 0])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"right": "nope_v", "left": "1_ground_force_v"}, "no column 'nope_vx'"),
        ({"right": "ground_force_v", "left": "ground_force_v"}, "both legs"),
    ],
)
def test_bad_leg_assignment(tmp_path, kwargs, message):
    with pytest.raises(InputError, match=message):
        load_grf(_mot(tmp_path), **kwargs)


def test_external_loads_without_a_left_foot(tmp_path):
    with pytest.raises(InputError, match="calcn_r"):
        load_grf(_mot(tmp_path), external_loads=_loads(tmp_path, right_body="femur_r"))


def test_bad_time_and_nan(tmp_path):
    rows = np.r_[0:500, 400:len(T)]  # time goes back
    with pytest.raises(InputError, match="not strictly increasing"):
        load_grf(_mot(tmp_path, rows), right="ground_force_v", left="1_ground_force_v")
    rows = np.r_[0:500, 1500:len(T)]  # a 1 s hole
    with pytest.raises(InputError, match="gap"):
        load_grf(_mot(tmp_path, rows), right="ground_force_v", left="1_ground_force_v")
    log = write_log(tmp_path / "nan.h5", {"t_s": T, "grf_vertical_n_r": np.where(T > 1, np.nan, 1.0),
                                           "grf_vertical_n_l": T}, simulated=True)
    with pytest.raises(InputError, match="999 samples of the right-leg GRF are NaN"):
        load_grf(log)
    short = write_log(tmp_path / "short.h5", {"t_s": T, "grf_vertical_n_r": T}, simulated=True)
    with pytest.raises(InputError, match="lacks grf_vertical_n_l"):
        load_grf(short)
    with pytest.raises(InputError, match="unknown GRF file type"):
        (tmp_path / "x.txt").write_text("1")
        load_grf(tmp_path / "x.txt")


def test_leg_signal_from_csv_log_and_mot(tmp_path):
    csv = tmp_path / "exo.csv"
    csv.write_text("time_s,measured_force_n_r,measured_force_n_l\n" +
                   "\n".join(f"{t:.3f},{2 * t:.6f},{3 * t:.6f}" for t in T[:50]))
    t, x = load_leg_signal(csv, "measured_force_n")
    np.testing.assert_allclose(x["l"], 3 * T[:50], atol=1e-6)
    mot = write_table(tmp_path / "exo.sto", ["time", "measured_force_n_r", "measured_force_n_l"],
                      np.column_stack([T, T, -T]))
    np.testing.assert_allclose(load_leg_signal(mot, "measured_force_n")[1]["l"], -T)
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,measured_force_n_r\n0,1\n0.001,2\n")
    with pytest.raises(InputError, match="missing column"):
        load_leg_signal(bad, "measured_force_n")
    holes = tmp_path / "holes.csv"
    holes.write_text("time_s,measured_force_n_r,measured_force_n_l\n" +
                     "\n".join(f"{t:.3f},{t},{'' if i == 20 else t}" for i, t in enumerate(T[:50])))
    with pytest.raises(InputError, match="NaN"):
        load_leg_signal(holes, "measured_force_n")
