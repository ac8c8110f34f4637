"""C3D through ezc3d: markers, analog channels and force platforms, written here in code."""

import numpy as np
import pytest

from hipexo.errors import InputError
from hipexo.io.c3d import read_c3d, write_c3d
from hipexo.io.grf import lab_to_hipexo, load_grf

LABELS = [f"{k}{i}" for i in (1, 2) for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]


def _trial(tmp_path, n_frames=100, ratio=10):
    rng = np.random.default_rng(3)
    n = n_frames * ratio
    t = np.arange(n) / 1000.0
    # GRF on each foot in the hipexo frame (x forward, y up): a smooth stance-like vertical.
    grf = {leg: np.column_stack([30 * np.sin(2 * np.pi * t + ph), 600 + 200 * np.sin(4 * np.pi * t + ph),
                                 10 * np.cos(2 * np.pi * t)]) for leg, ph in (("r", 0.0), ("l", 1.0))}
    basis = np.column_stack([[1, 0, 0], [0, 0, 1], [0, -1, 0]])  # hipexo axes in the lab (z up)
    plate = {leg: -(g @ basis.T) for leg, g in grf.items()}  # force on the plate, lab frame
    analogs = np.zeros((n, 12))
    analogs[:, 0:3] = plate["l"]  # platform 1 = left belt
    analogs[:, 6:9] = plate["r"]  # platform 2 = right belt
    analogs[:, 3:6] = rng.normal(size=(n, 3))
    markers = rng.normal(size=(n_frames, 3, 3)) * 100
    path = write_c3d(tmp_path / "trial.c3d", point_rate_hz=100, marker_labels=["A", "B", "C"], markers=markers,
                     analog_rate_hz=1000, analog_labels=LABELS, analogs=analogs,
                     platform_channels=[(1, 2, 3, 4, 5, 6), (7, 8, 9, 10, 11, 12)])
    return path, t, grf, analogs, markers


def test_markers_analogs_and_platforms_round_trip(tmp_path):
    path, t, grf, analogs, markers = _trial(tmp_path)
    data = read_c3d(path)
    assert data.marker_labels == ["A", "B", "C"] and data.analog_labels == LABELS
    np.testing.assert_allclose(data.markers, markers, rtol=1e-5, atol=1e-3)  # C3D stores float32
    np.testing.assert_allclose(data.analogs, analogs, rtol=1e-6, atol=1e-4)
    np.testing.assert_allclose(data.analog_time_s, t, atol=1e-12)
    assert len(data.platform_forces) == 2
    # Plates aligned with the lab: ezc3d's lab-frame force is the channels' Fx Fy Fz.
    np.testing.assert_allclose(data.platform_forces[0], analogs[:, 0:3], rtol=1e-6, atol=1e-3)
    np.testing.assert_allclose(data.platform_forces[1], analogs[:, 6:9], rtol=1e-6, atol=1e-3)


def test_grf_from_c3d_platforms_and_channel_prefixes(tmp_path):
    path, t, grf, _, _ = _trial(tmp_path)
    trial = load_grf(path, right="2", left="1")
    assert trial.source == "c3d" and len(trial.notes) == 2  # both negated: file holds plate forces
    for leg in ("r", "l"):
        np.testing.assert_allclose(trial.force_n[leg], grf[leg], rtol=1e-6, atol=1e-3)
    # The same forces as plain analog channels named <prefix>x/y/z, no FORCE_PLATFORM group.
    basis = np.column_stack([[1, 0, 0], [0, 0, 1], [0, -1, 0]])
    channels = np.column_stack([grf["r"] @ basis.T, grf["l"] @ basis.T])  # already reactions
    plain = write_c3d(tmp_path / "plain.c3d", point_rate_hz=100, marker_labels=["A"], markers=np.zeros((100, 1, 3)),
                      analog_rate_hz=1000, analog_labels=["FRx", "FRy", "FRz", "FLx", "FLy", "FLz"],
                      analogs=channels)
    by_channel = load_grf(plain, right="FR", left="FL")
    assert by_channel.notes == []
    for leg in ("r", "l"):
        np.testing.assert_allclose(by_channel.force_n[leg], grf[leg], rtol=1e-6, atol=1e-3)
    with pytest.raises(InputError, match="no force platform 3"):
        load_grf(path, right="3", left="1")
    with pytest.raises(InputError, match="no analog channel 'Qx'"):
        load_grf(path, right="Q", left="1")
    with pytest.raises(InputError, match="platform numbers"):
        load_grf(path, external_loads=tmp_path / "x.xml")


def test_lab_rotation_is_proper_and_follows_the_named_axes():
    lab = np.eye(3)
    r = lab_to_hipexo(lab, "z", "-y")  # walking along -y, z up
    assert np.isclose(np.linalg.det(r), 1.0)
    np.testing.assert_allclose(lab_to_hipexo(np.array([[0.0, -2.0, 5.0]]), "z", "-y"), [[2.0, 5.0, 0.0]])
    with pytest.raises(InputError, match="must differ"):
        lab_to_hipexo(lab, "z", "-z")


@pytest.mark.parametrize("content", [b"", b"not a c3d file at all" * 50, bytes(range(256)) * 4])
def test_garbage_is_an_input_error(tmp_path, content):
    path = tmp_path / "bad.c3d"
    path.write_bytes(content)
    with pytest.raises(InputError, match="bad.c3d") as err:
        read_c3d(path)
    assert "\n" not in str(err.value)


def test_truncated_c3d_is_an_input_error(tmp_path):
    path, *_ = _trial(tmp_path)
    raw = path.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(raw[: len(raw) // 3])
    with pytest.raises(InputError):
        load_grf(cut, right="2", left="1")
