"""Outlier strides: median +- 1.5 IQR band, removed when outside for > the set fraction."""

import numpy as np
import pytest

from hipexo.analysis.strides import outlier_strides, outside_band_fraction
from hipexo.errors import InputError

X = np.linspace(0, 1, 101)
BASE = np.sin(2 * np.pi * X) + 0.5 * np.sin(4 * np.pi * X) + 2.0


def _normal(n=40):
    # Amplitudes evenly spread over +-5 %: quartiles at -+2.5 %, band +-7.5 %, all inside.
    return BASE * np.linspace(0.95, 1.05, n)[:, None]


def test_injected_outliers_are_removed_exactly():
    curves = _normal()
    bump_short = BASE.copy()
    bump_short[10:30] *= 1.5  # 20 of 101 samples outside (19.8 % < 30 %): kept
    bump_long = BASE.copy()
    bump_long[10:51] *= 1.5  # 41 of 101 samples outside (40.6 % > 30 %): removed
    shifted = np.sin(2 * np.pi * (X - 0.15)) + 0.5 * np.sin(4 * np.pi * (X - 0.15)) + 2.0
    scaled = BASE * 1.3
    curves = np.vstack([curves[:7], bump_short, curves[7:20], bump_long, shifted, curves[20:], scaled])
    mask = outlier_strides(curves)
    np.testing.assert_array_equal(np.flatnonzero(mask), [21, 22, len(curves) - 1])
    frac = outside_band_fraction(curves)
    assert frac[7] == pytest.approx(20 / 101) and frac[21] == pytest.approx(41 / 101)
    assert np.all(frac[~mask] <= 0.30)


def test_fraction_threshold_and_any_signal_rule():
    curves = _normal(20)
    curves[5, :35] *= 1.5  # 35 / 101 = 34.7 % outside
    assert outlier_strides(curves).sum() == 1
    assert outlier_strides(curves, max_outside_fraction=0.4).sum() == 0
    other = _normal(20)
    other[9] += 5.0
    np.testing.assert_array_equal(np.flatnonzero(outlier_strides([curves, other])), [5, 9])
    three_d = np.stack([curves, other], axis=-1)  # channels: a stride is out if any channel is
    np.testing.assert_array_equal(np.flatnonzero(outlier_strides(three_d)), [5, 9])


def test_zero_width_band_and_few_strides():
    curves = np.zeros((10, 101))
    curves[:, :50] = _normal(10)[:, :50]  # second half all zero (swing): IQR 0 there
    assert not outlier_strides(curves).any()
    assert not outlier_strides(np.vstack([_normal(3)[:, :], 10 * BASE])[:3]).any()  # < 4 strides


def test_bad_curves():
    with pytest.raises(InputError, match="different numbers of strides"):
        outlier_strides([np.zeros((5, 101)), np.zeros((6, 101))])
    with pytest.raises(InputError, match="NaN"):
        outlier_strides(np.full((5, 101), np.nan))


def test_false_positive_rate_of_the_default_fraction_under_gaussian_variability():
    # The documented basis of the 30 % default: smooth Gaussian stride-to-stride variation.
    rng = np.random.default_rng(7)
    flagged = []
    for _ in range(40):
        n = 100
        amp = 1 + 0.05 * rng.standard_normal((n, 1))
        shift = 0.01 * rng.standard_normal((n, 1))
        k = np.arange(1, 6)[None, :, None]
        coef = rng.standard_normal((n, 5, 2)) * 0.05 / k[..., 0][..., None]
        wiggle = (coef[..., :1] * np.sin(2 * np.pi * k * X) + coef[..., 1:] * np.cos(2 * np.pi * k * X)).sum(1)
        curves = amp * (np.sin(2 * np.pi * (X - shift)) + 0.5 * np.sin(4 * np.pi * (X - shift))) + wiggle
        flagged.append(outlier_strides(curves).mean())
    assert 0.01 < np.mean(flagged) < 0.06
