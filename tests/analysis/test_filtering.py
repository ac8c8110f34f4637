"""Zero-lag Butterworth: analytic gains at the cutoff, and agreement with OpenSim's own filter."""

import numpy as np
import opensim as osim
import pytest

from hipexo.analysis.filtering import lowpass, two_pass_correction
from hipexo.errors import InputError

FS = 1000.0
T = np.arange(0, 20, 1 / FS)


def _gain(f_hz, **kw):
    y = lowpass(np.sin(2 * np.pi * f_hz * T), FS, 6.0, **kw)
    mid = slice(len(T) // 4, 3 * len(T) // 4)
    return np.sqrt(2 * np.mean(y[mid] ** 2))


def test_gain_at_the_cutoff_is_half_without_and_root_half_with_the_two_pass_correction():
    # |H|^2 per pass = 1/2 at the cutoff (Butterworth), two passes multiply: 0.5 in amplitude.
    assert _gain(6.0) == pytest.approx(0.5, abs=2e-4)
    assert _gain(6.0, correct_two_pass=True) == pytest.approx(1 / np.sqrt(2), abs=2e-4)
    # Winter's factor for a 2nd-order filter run twice is 0.802.
    assert two_pass_correction(2) == pytest.approx(0.8022, abs=1e-4)


def test_passband_and_stopband_match_the_butterworth_formula():
    for f in (1.0, 12.0, 24.0):
        # Two passes of a 3rd-order Butterworth (bilinear, prewarped): 1 / (1 + (W/Wc)^6).
        ratio = np.tan(np.pi * f / FS) / np.tan(np.pi * 6.0 / FS)
        assert _gain(f) == pytest.approx(1 / (1 + ratio**6), rel=2e-3, abs=1e-5)


def test_matches_opensims_lowpass_iir_in_the_interior():
    rng = np.random.default_rng(0)
    t = np.arange(0, 4, 0.005)
    x = np.sin(2 * np.pi * 1.3 * t) + 0.3 * np.sin(2 * np.pi * 9 * t) + 0.2 * rng.standard_normal(len(t))
    table = osim.TimeSeriesTable()
    table.setColumnLabels(["x"])
    for ti, xi in zip(t, x, strict=True):
        table.appendRow(float(ti), osim.RowVector([float(xi)]))
    osim.TableUtilities.filterLowpass(table, 6.0, True)  # pads: the table grows at both ends
    keep = np.isin(np.round(np.array(table.getIndependentColumn()), 9), np.round(t, 9))
    theirs = table.getDependentColumn("x").to_numpy()[keep]
    ours = lowpass(x, 200.0, 6.0)
    # Same filter: identical (1e-14) away from the ends, where the two start up differently.
    assert np.max(np.abs(ours[200:600] - theirs[200:600])) < 1e-9 * np.ptp(x)
    assert np.max(np.abs(ours - theirs)) < 1e-5 * np.ptp(x)


def test_bad_inputs():
    with pytest.raises(InputError, match="NaN"):
        lowpass(np.array([1.0, np.nan] * 20), FS)
    with pytest.raises(InputError, match="half the sample rate"):
        lowpass(np.zeros(100), 10.0, 6.0)
    with pytest.raises(InputError, match="too short"):
        lowpass(np.zeros(5), FS)
