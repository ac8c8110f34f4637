"""`belt_kinetics(start=)` computes only a record's final window (the study's recordings):
the window must equal the whole record's kinetics there, to the last bit, wherever it starts
(in swing, on a contact's first sample, inside a contact)."""

import numpy as np
import pytest

from hipexo.twin.config import TwinConfig
from hipexo.twin.gait_kinetics import belt_kinetics, scale_extension, total_hip_moment_nm
from hipexo.twin.walking import generate_walking

FIELDS = ("force_x_n", "force_y_n", "force_z_n", "cop_x_m", "cop_z_m")


@pytest.fixture(scope="module")
def walk():
    return generate_walking(40.0, 72.0, seed=11, cfg=TwinConfig())


def _starts(walk):
    fv = walk.grf_vertical_n
    on = fv[:, 0] > 0.02 * 2.0 * fv.mean()
    rise = np.flatnonzero(on & ~np.r_[False, on[:-1]])
    k = int(rise[len(rise) // 2])
    swing = int(np.flatnonzero(~on[k:])[0]) + k + 5
    return [0, 1, k - 1, k, k + 1, k + 200, swing, walk.t_s.size - 30000, walk.t_s.size - 1]


@pytest.mark.parametrize("knobs", [{}, {"push_off_gain": 1.2, "valley_bw": 0.2}])
def test_the_window_equals_the_whole_record_there_bit_for_bit(walk, knobs):
    whole = belt_kinetics(walk.t_s, walk.grf_vertical_n, **knobs)
    for start in _starts(walk):
        part = belt_kinetics(walk.t_s, walk.grf_vertical_n, start=start, **knobs)
        assert np.array_equal(part.t_s, walk.t_s[start:])
        for name in FIELDS:
            assert np.array_equal(getattr(part, name), getattr(whole, name)[start:]), (name, start)


def test_a_start_outside_the_record_is_refused(walk):
    with pytest.raises(ValueError, match="start"):
        belt_kinetics(walk.t_s, walk.grf_vertical_n, start=walk.t_s.size)


def test_scaling_the_normative_moment_is_the_adapted_walkers_moment(walk):
    plain = total_hip_moment_nm(walk.t_s, walk.heel_strikes_s, 72.0)
    adapted = total_hip_moment_nm(walk.t_s, walk.heel_strikes_s, 72.0, 0.8)
    assert np.array_equal(scale_extension(plain, 0.8), adapted)
    ext = plain > 0
    np.testing.assert_allclose(adapted[ext], 0.8 * plain[ext], rtol=1e-15)  # by hand
    assert np.array_equal(adapted[~ext], plain[~ext])
