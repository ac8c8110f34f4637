"""A trial's recordings: compact HDF5 and OpenSim text hold the same values, and the analysis
gives the same numbers from either file and from the worker's memory."""

import h5py
import numpy as np
import pandas as pd
import pytest

from hipexo.errors import InputError
from hipexo.io.logfile import quantise, read_log, write_log
from hipexo.study import layout as L
from hipexo.study.recordings import parse_formats, read_recordings
from hipexo.study.runner import StudyOptions, _trial_tasks, prepare_virtual
from hipexo.study.trial_analysis import analyse_recordings, biomech_trial
from hipexo.study.virtual import simulate_trial


def test_compact_log_stores_counts_and_reads_back_the_quantised_values(tmp_path):
    x = np.array([1.234567, -0.005001, 700.004999, 0.0])
    path = write_log(tmp_path / "c.h5", {"t_s": np.arange(4.0), "grf_vertical_n_r": x,
                                         "bad": np.array([1.0, np.nan, 2.0, 3.0])},
                     simulated=True, scales={"grf_vertical_n_r": 0.01, "bad": 0.01}, compress=True)
    with h5py.File(path) as f:
        assert f["grf_vertical_n_r"].dtype == np.int32
        assert f["grf_vertical_n_r"][()].tolist() == [123, -1, 70000, 0]  # by hand
        assert f["grf_vertical_n_r"].attrs["scale"] == 0.01
        assert f["bad"].dtype == np.float64  # NaN cannot be counted: stored as it is
        assert f.attrs["format_version"] == 2 and f["t_s"].compression == "gzip"
    signals, _ = read_log(path)
    np.testing.assert_allclose(signals["grf_vertical_n_r"], [1.23, -0.01, 700.0, 0.0], atol=1e-12)
    assert np.array_equal(signals["grf_vertical_n_r"], quantise(x, 0.01))  # bit for bit
    assert np.array_equal(signals["t_s"], np.arange(4.0))


def test_smooth_signals_are_stored_as_differences_and_read_back_exactly(tmp_path):
    t = np.arange(20000) * 1e-3
    smooth = 100.0 * np.sin(2 * np.pi * t / 1.1)  # differences of a few counts: stored as deltas
    noise = np.random.default_rng(0).normal(0.0, 50.0, t.size)  # white: stored as counts
    path = write_log(tmp_path / "d.h5", {"t_s": t, "a_nm_r": smooth, "b_nm_r": noise},
                     simulated=False, scales={"a_nm_r": 1e-3, "b_nm_r": 1e-3}, compress=True)
    with h5py.File(path) as f:
        assert int(f["a_nm_r"].attrs.get("delta", 0)) == 1
        assert int(f["b_nm_r"].attrs.get("delta", 0)) == 0
        assert f["a_nm_r"][1] == np.rint(smooth[1] / 1e-3) - np.rint(smooth[0] / 1e-3)
    signals, _ = read_log(path)
    assert np.array_equal(signals["a_nm_r"], quantise(smooth, 1e-3))
    assert np.array_equal(signals["b_nm_r"], quantise(noise, 1e-3))
    assert np.abs(signals["a_nm_r"] - smooth).max() <= 0.5e-3 + 1e-12


def test_formats_are_checked():
    assert parse_formats("mot, STO") == ("mot", "sto")
    assert parse_formats(None) == ("h5",)
    with pytest.raises(InputError, match="--formats"):
        parse_formats("csv")


@pytest.fixture(scope="module")
def one_trial(tmp_path_factory):
    out = tmp_path_factory.mktemp("rec")
    opts = StudyOptions(n_participants=2, time_scale=0.1, progress=False)
    root, cohort, schedule, info = prepare_virtual(out, opts)
    parts = pd.read_csv(root / "participants.csv", dtype={"participant": str}).set_index("participant")
    tasks = _trial_tasks(root, out, schedule, parts, info, cohort, 0, ("h5", "mot", "sto"))
    task = next(t for t in tasks if t["kind"] == "powered")
    _, rec = simulate_trial(task)
    data = L.StudyData(root=root, participants=parts, schedule=schedule, info=info)
    return data, task, rec


def _analysis(data, task, rec):
    pid, cond = task["participant_id"], task["condition"]
    return analyse_recordings(rec, pid, cond, task["kind"], data.mass_kg(pid),
                              data.belt_speed_m_per_s, data.folder(pid, cond))


def _same(a, b):
    assert a["row"].keys() == b["row"].keys()
    for k, v in a["row"].items():
        assert v == b["row"][k] or (v != v and b["row"][k] != b["row"][k]), k
    for k, v in a["curves"].items():
        assert np.array_equal(v, b["curves"][k]), k


def test_memory_binary_and_text_recordings_give_identical_biomechanics(one_trial):
    data, task, rec = one_trial
    pid, cond = task["participant_id"], task["condition"]
    folder = data.folder(pid, cond)
    assert {p.name for p in folder.iterdir()} >= {"grf.h5", "grf.mot", "moments.h5", "moments.sto",
                                                  "exo.h5"}
    from_memory = _analysis(data, task, rec)
    from_binary = biomech_trial(data, pid, cond, task["kind"])
    stored = read_recordings(data, pid, cond, task["kind"])
    assert np.array_equal(stored.grf_n["r"], rec.grf_n["r"])
    assert np.array_equal(stored.moments[1]["l"], rec.moments[1]["l"])
    for name in ("grf.h5", "moments.h5"):  # the text files alone
        (folder / name).rename(folder / (name + ".off"))
    try:
        from_text = biomech_trial(data, pid, cond, task["kind"])
    finally:
        for name in ("grf.h5", "moments.h5"):
            (folder / (name + ".off")).rename(folder / name)
    _same(from_memory, from_binary)
    _same(from_memory, from_text)
    assert from_memory["row"]["strides_r"] > 3


def test_the_exo_log_holds_whole_counts_of_its_resolution(one_trial):
    data, task, rec = one_trial
    signals, _ = read_log(data.folder(task["participant_id"], task["condition"]) / "exo.h5")
    assert signals["measured_force_n_r"].dtype == np.float64
    counts = signals["measured_force_n_r"] / 0.01
    np.testing.assert_allclose(counts, np.rint(counts), atol=1e-6)  # whole counts of 0.01 N
    assert np.array_equal(rec.exo_force[1]["r"], signals["measured_force_n_r"])
