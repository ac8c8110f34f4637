"""The compiled zero-lag filter is scipy.signal.sosfiltfilt (odd padding), bit for bit."""

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from hipexo.analysis.zero_lag import default_padlen, sosfiltfilt_rows
from hipexo.errors import InputError


@pytest.mark.parametrize("design", [
    (4, 10.0, "highpass"),  # the tracking metrics' oscillation filter
    (3, 6.0, "low"),  # OpenSim's 6 Hz coordinate filter
    (2, 40.0, "low"),
    (1, 2.0, "highpass"),  # one section with b2 = a2 = 0: scipy shortens the padding
])
@pytest.mark.parametrize("n", [16, 17, 500, 6001])
def test_equals_scipy_to_the_last_bit(design, n):
    order, fc, kind = design
    sos = butter(order, fc, btype=kind, fs=1000.0, output="sos")
    pad = default_padlen(sos)
    if n <= pad:
        pytest.skip("shorter than scipy's padding")
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.standard_normal((3, n)), axis=1) + 5.0 * np.sin(np.arange(n) * 0.05)
    got = sosfiltfilt_rows(sos, x)
    assert np.array_equal(got, sosfiltfilt(sos, x, axis=-1))
    # a row filtered with others is the row filtered alone
    assert np.array_equal(got[1], sosfiltfilt(sos, x[1]))


def test_explicit_padlen_equals_scipy():
    sos = butter(3, 6.0, fs=1000.0, output="sos")
    x = np.random.default_rng(0).standard_normal((2, 3000))
    for padlen in (0, 1, 70, 2999):
        assert np.array_equal(sosfiltfilt_rows(sos, x, padlen), sosfiltfilt(sos, x, padlen=padlen))


def test_default_padlen_is_scipys():
    # scipy: 3 x (2 x sections + 1) taps, one tap fewer per first-order section (b2 = a2 = 0)
    assert default_padlen(butter(4, 10.0, btype="highpass", fs=1000.0, output="sos")) == 15
    assert default_padlen(butter(3, 6.0, fs=1000.0, output="sos")) == 12
    assert default_padlen(butter(1, 6.0, fs=1000.0, output="sos")) == 6


def test_too_short_or_misshapen_input_is_a_one_line_error():
    sos = butter(4, 10.0, btype="highpass", fs=1000.0, output="sos")
    with pytest.raises(InputError, match="signal of 15 samples is too short for an odd "
                                         "extension of 15"):
        sosfiltfilt_rows(sos, np.zeros((1, 15)))
    with pytest.raises(InputError, match="extension of -1"):
        sosfiltfilt_rows(sos, np.zeros((1, 100)), padlen=-1)
    with pytest.raises(InputError, match="rows, samples"):
        sosfiltfilt_rows(sos, np.zeros(100))
    with pytest.raises(InputError, match="sections, 6"):
        sosfiltfilt_rows(sos[:, :5], np.zeros((1, 100)))


def test_the_final_samples_alone_equal_scipys_tail():
    sos = butter(3, 6.0, fs=1000.0, output="sos")
    x = np.cumsum(np.random.default_rng(2).standard_normal((2, 4000)), axis=1)
    ref = sosfiltfilt(sos, x, axis=-1, padlen=150)
    for last in (1, 77, 4000):
        assert np.array_equal(sosfiltfilt_rows(sos, x, 150, last=last), ref[:, -last:])
    for bad in (0, 4001):
        with pytest.raises(InputError, match=f"last must be 1-4000 samples, got {bad}"):
            sosfiltfilt_rows(sos, x, 150, last=bad)
