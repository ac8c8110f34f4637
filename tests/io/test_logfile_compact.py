"""Compact hipexo logs (io/logfile.py): int16 delta counts with a `first` attribute, logs of the
older layout (first count as the first difference), and the recordings' lossless clock."""

import h5py
import numpy as np

from hipexo.io.logfile import quantise, read_log, write_log
from hipexo.study.recordings import _Quantiser


def test_int16_deltas_with_a_large_first_count_read_back_exactly(tmp_path):
    t = np.arange(5000) * 1e-3
    force = 800.0 + 5.0 * np.sin(2 * np.pi * t)  # counts ~80000 at 0.01 N, steps of a few counts
    path = write_log(tmp_path / "a.h5", {"t_s": t, "f": force}, simulated=True,
                     scales={"f": 0.01}, compress=True)
    with h5py.File(path) as f:
        ds = f["f"]
        assert ds.dtype == np.int16 and int(ds.attrs["delta"]) == 1
        assert int(ds.attrs["first"]) == 80000 and ds[0] == 0
    sig, _ = read_log(path)
    np.testing.assert_array_equal(sig["f"], quantise(force, 0.01))
    assert np.abs(sig["f"] - force).max() <= 0.005 + 1e-12  # half a count


def test_a_log_of_the_older_layout_still_reads(tmp_path):
    # format_version 2 as first written: int32 first differences, the first count first
    counts = np.array([80000, 80003, 80001, 79990], dtype=np.int32)
    with h5py.File(tmp_path / "old.h5", "w") as f:
        f.attrs["format"], f.attrs["format_version"], f.attrs["simulated"] = "hipexo-log", 2, 1
        f["t_s"] = np.arange(4) * 1e-3
        f["f"] = np.diff(counts, prepend=np.int32(0))
        f["f"].attrs["scale"], f["f"].attrs["delta"] = 0.01, np.uint8(1)
    sig, _ = read_log(tmp_path / "old.h5")
    np.testing.assert_array_equal(sig["f"], counts * 0.01)


def test_the_clock_is_stored_as_counts_only_when_that_is_exact(tmp_path):
    t = 270.0 + np.arange(30000) * 1e-3
    t = np.rint(t / 1e-3) * 1e-3  # the twin's k x 1 ms
    assert _Quantiser().clock_scale(t) == {"t_s": 1e-3}
    path = write_log(tmp_path / "t.h5", {"t_s": t}, simulated=True, scales=_Quantiser().clock_scale(t),
                     compress=True)
    np.testing.assert_array_equal(read_log(path)[0]["t_s"], t)  # bit for bit
    jittered = t + np.random.default_rng(0).normal(0, 1e-7, t.size)
    assert _Quantiser().clock_scale(jittered) == {}  # a recorded clock: kept as float64
