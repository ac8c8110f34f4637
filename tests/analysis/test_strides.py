import numpy as np
import pytest

from hipexo.analysis.strides import time_normalise
from hipexo.errors import InputError


def test_time_normalise_linear_signal_is_exact():
    # A linear signal is reproduced exactly by linear interpolation, whatever the stride times.
    t = np.arange(0, 5.0, 0.001)
    hs = np.array([0.1, 1.15, 2.2, 3.31])
    out = time_normalise(t, 3.0 * t + 1.0, hs)
    assert out.shape == (3, 101)
    expected = 3.0 * (hs[:-1, None] + np.diff(hs)[:, None] * np.linspace(0, 1, 101)) + 1.0
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-9)


def test_time_normalise_multichannel_and_drops_strides_outside():
    t = np.arange(0, 2.0, 0.001)
    x = np.column_stack([np.sin(t), np.cos(t)])
    out = time_normalise(t, x, [0.0, 1.0, 3.0])
    assert out.shape == (1, 101, 2)
    np.testing.assert_allclose(out[0, -1], [np.sin(1.0), np.cos(1.0)], atol=1e-6)


def test_time_normalise_rejects_unequal_lengths():
    with pytest.raises(InputError, match="samples"):
        time_normalise(np.arange(10.0), np.arange(9.0), [0.0, 5.0])
