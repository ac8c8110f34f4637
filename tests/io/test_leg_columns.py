"""Leg force columns found from names, an ExternalLoads file beside the GRF, or foot markers.

Each case has its truth built in: the right and left forces written under the convention's
names differ, so a swapped or wrong assignment fails the comparison.
"""

import numpy as np
import pytest

from hipexo.errors import InputError
from hipexo.io.c3d import write_c3d
from hipexo.io.external_loads import ExternalForceSpec, ExternalLoadsSpec, write_external_loads
from hipexo.io.grf import load_grf
from hipexo.io.leg_columns import detect_leg_prefixes, foot_markers, force_prefixes
from hipexo.io.opensim_files import write_table

T = np.arange(0, 2, 0.001)
FR = np.column_stack([np.sin(T), 700 + 100 * np.cos(T), 0.1 * T])
FL = np.column_stack([np.cos(T), 650 - 50 * np.sin(T), -0.2 * T])


def _mot(path, right, left, extra=()):
    cols = ["time"] + [f"{right}{a}" for a in "xyz"] + [f"{left}{a}" for a in "xyz"]
    cols += [f"{p}{a}" for p in extra for a in "xyz"]
    data = np.column_stack([T, FR, FL] + [np.zeros((len(T), 3))] * len(extra))
    return write_table(path, cols, data)


@pytest.mark.parametrize("right, left, points", [
    ("ground_force_r_v", "ground_force_l_v", ("ground_force_r_p", "ground_force_l_p")),  # hipexo
    ("r_ground_force_v", "l_ground_force_v", ("r_ground_force_p", "l_ground_force_p", "r_ground_torque_")),
    ("R_GRF_v", "L_GRF_v", ()),
    ("ground_force_v", "1_ground_force_v", ("ground_force_p", "1_ground_force_p", "ground_torque_")),
    ("right_force_v", "left_force_v", ()),
])
def test_conventions_are_detected(tmp_path, right, left, points):
    trial = load_grf(_mot(tmp_path / "grf.mot", right, left, points))
    np.testing.assert_allclose(trial.force_n["r"], FR, rtol=1e-11)
    np.testing.assert_allclose(trial.force_n["l"], FL, rtol=1e-11)
    assert any(right in n for n in trial.notes)


def test_point_and_torque_columns_are_not_forces():
    cols = [f"{p}{a}" for p in ("ground_force_v", "ground_force_p", "ground_torque_", "1_ground_force_v",
                                "1_ground_force_p", "1_ground_torque_") for a in "xyz"]
    assert force_prefixes(cols) == ["ground_force_v", "1_ground_force_v"]


@pytest.mark.parametrize("prefixes", [("FP1_force_v", "FP2_force_v"), ("ground_force_v",),
                                      ("r_force_v", "r2_force_v", "l_force_v")])
def test_ambiguous_names_list_the_candidates(prefixes):
    cols = [f"{p}{a}" for p in prefixes for a in "xyz"]
    with pytest.raises(InputError) as err:
        detect_leg_prefixes(cols, "grf.mot")
    msg = str(err.value)
    assert "--right PREFIX --left PREFIX" in msg
    for p in prefixes:
        assert f"{p}x/y/z" in msg


def test_external_loads_beside_the_file_is_used(tmp_path):
    mot = _mot(tmp_path / "walk_grf.mot", "FP1_force_v", "FP2_force_v")
    with pytest.raises(InputError, match="cannot tell"):
        load_grf(mot)
    # plate 2 carries the right foot here: only the ExternalLoads file can say so
    spec = ExternalLoadsSpec(forces=(ExternalForceSpec("right", "calcn_r", "FP2_force_v"),
                                     ExternalForceSpec("left", "calcn_l", "FP1_force_v")),
                             datafile="walk_grf.mot")
    write_external_loads(tmp_path / "walk_loads.xml", spec)
    (tmp_path / "setup_id.xml").write_text("<OpenSimDocument><InverseDynamicsTool/></OpenSimDocument>")
    trial = load_grf(mot)
    np.testing.assert_allclose(trial.force_n["r"], FL, rtol=1e-11)
    np.testing.assert_allclose(trial.force_n["l"], FR, rtol=1e-11)
    assert "walk_loads.xml" in trial.notes[0]


def test_simulated_header_is_kept(tmp_path):
    cols = ["time"] + [f"ground_force_{leg}_v{a}" for leg in "rl" for a in "xyz"]
    path = write_table(tmp_path / "grf.mot", cols, np.column_stack([T, FR, FL]),
                       extra_header={"simulated": "yes"})
    assert load_grf(path).simulated
    plain = write_table(tmp_path / "plain.mot", cols, np.column_stack([T, FR, FL]))
    assert not load_grf(plain).simulated


def test_foot_marker_names():
    labels = ["RASI", "Sub:RHEE", "LHEE", "R_Toe", "L.Ankle", "RKNE", "right_heel", "LTOE", "LASI"]
    idx = foot_markers(labels)
    assert [labels[i] for i in idx["r"]] == ["Sub:RHEE", "R_Toe", "right_heel"]
    assert [labels[i] for i in idx["l"]] == ["LHEE", "L.Ankle", "LTOE"]


def _walking_c3d(path, right_plate: int, markers=True):
    """Two plates; the right foot is low (on its plate) while its plate is loaded."""
    rate, ratio, n_frames = 100, 10, 400
    t = np.arange(n_frames * ratio) / (rate * ratio)
    tm = np.arange(n_frames) / rate
    stride = 1.1
    load = {leg: np.clip(np.sin(2 * np.pi * (t / stride) + ph), 0, None) * 800 for leg, ph in (("r", 0.0), ("l", np.pi))}
    height = {leg: 50 + 80 * np.clip(-np.sin(2 * np.pi * (tm / stride) + ph), 0, None)
              for leg, ph in (("r", 0.0), ("l", np.pi))}  # mm, lab z up
    analogs = np.zeros((len(t), 12))
    plates = {right_plate: "r", 3 - right_plate: "l"}
    for k, leg in plates.items():
        analogs[:, 6 * (k - 1) + 2] = -load[leg]  # force on the plate, lab z up
    labels = ["RHEE", "RTOE", "LHEE", "LTOE"] if markers else ["A", "B", "C", "D"]
    xyz = np.zeros((n_frames, 4, 3))
    for j, leg in enumerate(("r", "r", "l", "l")):
        xyz[:, j, 0] = 100.0 * j + 10
        xyz[:, j, 1] = 150.0 if leg == "r" else -150.0
        xyz[:, j, 2] = height[leg]
    write_c3d(path, point_rate_hz=rate, marker_labels=labels, markers=xyz, analog_rate_hz=rate * ratio,
              analog_labels=[f"{c}{k}" for k in (1, 2) for c in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")],
              analogs=analogs, platform_channels=[(1, 2, 3, 4, 5, 6), (7, 8, 9, 10, 11, 12)])
    return load


@pytest.mark.parametrize("right_plate", [1, 2])
def test_c3d_platforms_assigned_from_foot_markers(tmp_path, right_plate):
    load = _walking_c3d(tmp_path / "w.c3d", right_plate)
    trial = load_grf(tmp_path / "w.c3d")
    np.testing.assert_allclose(trial.force_n["r"][:, 1], load["r"], atol=1e-3)
    np.testing.assert_allclose(trial.force_n["l"][:, 1], load["l"], atol=1e-3)
    assert f"right = platform {right_plate}" in trial.notes[0]


def test_c3d_without_foot_markers_asks(tmp_path):
    _walking_c3d(tmp_path / "w.c3d", 1, markers=False)
    with pytest.raises(InputError, match="no foot markers.*--right N --left N"):
        load_grf(tmp_path / "w.c3d")
