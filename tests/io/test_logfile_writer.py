"""The compact log's own chunk writer and attributes: what HDF5's filters and h5py's
high-level calls would store, so that any HDF5 reader reads the log (issue 14's speed work)."""

import zlib

import h5py
import numpy as np
import pytest

from hipexo.io.logfile import counts_of, quantise, quantise_counts, read_log, write_log

RNG = np.random.default_rng(3)


@pytest.mark.parametrize("n", [1, 7, 65536, 65537, 150000])
def test_deflated_chunks_read_back_through_hdf5s_own_filters(tmp_path, n):
    t = np.arange(n) * 1e-3
    sig = {"t_s": t, "force_n_r": RNG.normal(0.0, 300.0, n), "big_nm_r": np.cumsum(RNG.normal(0, 5e3, n)),
           "raw": RNG.normal(size=n), "flag_r": (RNG.random(n) > 0.5).astype(np.uint8)}
    scales = {"t_s": 1e-3, "force_n_r": 0.01, "big_nm_r": 1e-3}
    path = write_log(tmp_path / "a.h5", sig, simulated=True, scales=scales, compress=True)
    with h5py.File(path) as f:  # HDF5 inflates and unshuffles the chunks itself
        for name in sig:
            ds = f[name]
            assert ds.compression == "gzip" and ds.shuffle and ds.shape == (n,)
            assert ds.maxshape == (None,) and ds.chunks == (min(n, 65536),)  # appendable
            if name == "raw":
                assert np.array_equal(ds[()], sig["raw"])
    got, _ = read_log(path)
    for name, x in sig.items():
        want = quantise(x, scales[name]) if name in scales else x
        assert np.array_equal(got[name], want), name


def test_a_chunk_is_a_zlib_stream_of_the_shuffled_bytes(tmp_path):
    """Second method: the stored bytes, inflated by zlib and unshuffled by hand."""
    x = RNG.normal(0.0, 1.0, 1000)
    path = write_log(tmp_path / "b.h5", {"x": x}, simulated=False, compress=True)
    with h5py.File(path) as f:
        mask, raw = f["x"].id.read_direct_chunk((0,))
    assert mask == 0
    unshuffled = np.frombuffer(zlib.decompress(raw), np.uint8).reshape(8, -1).T.copy()
    assert np.array_equal(unshuffled.view(np.float64).ravel(), x)


def test_attributes_have_the_types_of_h5pys_own_writing(tmp_path):
    t = np.arange(3000) * 1e-3
    smooth = 200.0 + 50.0 * np.sin(2 * np.pi * t)  # stored as differences, from a first count
    path = write_log(tmp_path / "c.h5", {"t_s": t, "measured_force_n_r": smooth},
                     simulated=True, config={"a": 1}, scales={"measured_force_n_r": 0.01},
                     compress=True)
    ref = tmp_path / "ref.h5"
    with h5py.File(ref, "w") as f:  # the same values written by h5py's high-level calls
        f.attrs["format"], f.attrs["format_version"], f.attrs["simulated"] = "x", 2, np.uint8(1)
        d = f.create_dataset("d", data=np.zeros(2))
        d.attrs["description"], d.attrs["scale"] = "load-cell force, N", 0.01
        d.attrs["delta"], d.attrs["first"] = np.uint8(1), np.int64(5)
    with h5py.File(path) as a, h5py.File(ref) as b:
        pairs = [(a, b, k) for k in ("format", "format_version", "simulated")]
        pairs += [(a["measured_force_n_r"], b["d"], k) for k in ("description", "scale", "delta",
                                                                  "first")]
        for x, y, k in pairs:
            ia, ib = x.attrs.get_id(k), y.attrs.get_id(k)
            assert ia.get_type().equal(ib.get_type()) and ia.shape == ib.shape == (), k
        assert a.attrs["format"] == "hipexo-log" and a.attrs["format_version"] == 2
        assert a["measured_force_n_r"].attrs["description"] == "load-cell force, N"
        assert a["measured_force_n_r"].attrs["scale"] == 0.01
        assert a["measured_force_n_r"].attrs["first"] == 20000  # 200 N in 0.01 N counts


def test_counts_handed_over_are_stored_as_the_values_would_be(tmp_path):
    x = RNG.normal(0.0, 30.0, 5000)
    values, counts = quantise_counts(x, 0.01)
    assert np.array_equal(values, quantise(x, 0.01)) and np.array_equal(counts, counts_of(x, 0.01))
    assert np.array_equal(counts, np.rint(x / 0.01).astype(np.int32))  # by hand
    a = write_log(tmp_path / "a.h5", {"x": values}, simulated=False, scales={"x": 0.01},
                  compress=True, counts={"x": counts})
    b = write_log(tmp_path / "b.h5", {"x": x}, simulated=False, scales={"x": 0.01}, compress=True)
    assert np.array_equal(read_log(a)[0]["x"], read_log(b)[0]["x"])
    assert np.array_equal(read_log(a)[0]["x"], values)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 2.0**31 * 0.01])
def test_values_that_do_not_fit_counts_are_kept_as_floats(bad):
    x = np.array([1.0, bad, 2.0])
    assert counts_of(x, 0.01) is None
    assert np.array_equal(quantise(x, 0.01), x, equal_nan=True)
