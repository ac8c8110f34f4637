import numpy as np
import pytest

from hipexo.analysis.strides import time_normalise
from hipexo.config.defaults import EXO_MASS_KG, GRAVITY_M_PER_S2
from hipexo.twin.config import TwinConfig
from hipexo.twin.walking import generate_walking


@pytest.fixture(scope="module")
def walk():
    return generate_walking(120.0, 65.3, seed=4)


def test_hip_angle_normative_shape(walk):
    for j, leg in enumerate("rl"):
        curve = time_normalise(walk.t_s, np.rad2deg(walk.hip_angle_rad[:, j]), walk.heel_strikes_s[leg]).mean(0)
        assert curve[0] == pytest.approx(25.0, abs=0.5)
        assert curve.min() == pytest.approx(-15.0, abs=1.0)
        assert 45 <= np.argmin(curve) <= 55
        assert np.max(np.abs(np.diff(walk.hip_angle_rad[:, j]))) < 0.01  # smooth: < 0.6 deg/ms


def test_grf_matches_heel_strikes_and_stance(walk):
    cfg = TwinConfig()
    for j, leg in enumerate("rl"):
        hs = walk.heel_strikes_s[leg]
        g = walk.grf_vertical_n[:, j]
        inside = (walk.t_s >= hs[0]) & (walk.t_s < hs[-1])
        on = np.mean(g[inside] > 20.0)  # contact fraction of whole strides
        assert on == pytest.approx(cfg.stance_fraction, abs=0.01)
        # the GRF reaches 50 N within 8 ms of every true heel strike (a steep loading rise)
        for h in hs[1:-1]:
            k = int(np.ceil(h / cfg.dt_s))
            assert np.max(g[k : k + 8]) > 50.0 and np.max(g[k - 60 : k - 1]) < 20.0


def test_mean_vertical_grf_is_body_weight(walk):
    # steady walking: no net vertical momentum change over whole strides
    hs = walk.heel_strikes_s["r"]
    inside = (walk.t_s >= hs[0]) & (walk.t_s < hs[-1])
    weight = (65.3 + EXO_MASS_KG) * GRAVITY_M_PER_S2
    assert walk.grf_vertical_n[inside].sum(1).mean() == pytest.approx(weight, rel=2e-3)


def test_stride_variability_and_left_half_a_stride_later(walk):
    d = np.diff(walk.heel_strikes_s["r"])
    assert d.mean() == pytest.approx(1.1, rel=0.01)
    assert d.std() / d.mean() == pytest.approx(0.02, abs=0.007)
    lag = walk.heel_strikes_s["l"][:, None] - walk.heel_strikes_s["r"][None, :]
    nearest = lag[np.arange(lag.shape[0]), np.argmin(np.where(lag > 0, lag, 9), axis=1)]
    assert np.median(nearest) == pytest.approx(0.55, abs=0.02)


def test_seeded_and_reproducible():
    a = generate_walking(5.0, 70.0, seed=2)
    b = generate_walking(5.0, 70.0, seed=2)
    c = generate_walking(5.0, 70.0, seed=3)
    np.testing.assert_array_equal(a.grf_vertical_n, b.grf_vertical_n)
    assert not np.array_equal(a.grf_vertical_n, c.grf_vertical_n)


def test_compiled_pass_equals_the_vectorised_path():
    # sorted times take the compiled single pass, shuffled ones the numpy path: same numbers
    from hipexo.twin.walking import stride_sequence, walking_at

    cfg = TwinConfig(grf_noise_n=0.0)
    hs_r, hs_l, _ = stride_sequence(20.0, cfg, np.random.default_rng(4))
    t = np.arange(20000) * 1e-3
    perm = np.random.default_rng(5).permutation(t.size)
    a1, g1 = walking_at(t, hs_r, hs_l, 70.0, cfg, np.random.default_rng(0))
    a2, g2 = walking_at(t[perm], hs_r, hs_l, 70.0, cfg, np.random.default_rng(0))
    np.testing.assert_allclose(a1[perm], a2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(g1[perm], g2, rtol=0, atol=1e-9)
