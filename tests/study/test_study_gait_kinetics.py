import numpy as np
import pytest

from hipexo.analysis.strides import time_normalise
from hipexo.config.defaults import GRAVITY_M_PER_S2
from hipexo.twin.config import TwinConfig
from hipexo.twin.gait_kinetics import (
    belt_kinetics,
    com_velocity_m_per_s,
    hip_moment_nm_per_kg,
    stride_fraction,
    total_hip_moment_nm,
)
from hipexo.twin.walking import generate_walking

MASS = 65.3


@pytest.fixture(scope="module")
def walk():
    return generate_walking(20.0, MASS, seed=3, cfg=TwinConfig(grf_noise_n=0.0))


def _contacts(f, weight):
    on = f > 0.02 * weight  # belt_kinetics' contact threshold: 2 % of body weight
    edges = np.flatnonzero(np.diff(on.astype(int)))
    starts, ends = edges[::2] + 1, edges[1::2] + 1
    if on[0]:
        starts, ends = edges[1::2] + 1, edges[2::2] + 1
    return [(a, b) for a, b in zip(starts, ends, strict=False) if b > a]


def test_fore_aft_impulse_is_zero_per_contact_and_braking_comes_first(walk):
    k = belt_kinetics(walk.t_s, walk.grf_vertical_n)
    weight = (MASS + TwinConfig().exo_mass_kg) * GRAVITY_M_PER_S2
    for j in range(2):
        contacts = _contacts(walk.grf_vertical_n[:, j], 2 * walk.grf_vertical_n.mean())
        assert len(contacts) >= 15
        for a, b in contacts:
            fx = k.force_x_n[a:b, j]
            assert abs(fx.sum()) < 1e-9 * np.abs(fx).sum()  # zero impulse
            assert fx[: (b - a) // 3].mean() < 0 < fx[-(b - a) // 3:].mean()
    # peaks of 0.20 body weight (Winter 1991), medial forces 5 % of vertical
    assert k.force_x_n.min() / weight == pytest.approx(-0.20, abs=0.01)
    assert k.force_x_n.max() / weight == pytest.approx(0.20, abs=0.01)
    on_r = walk.grf_vertical_n[:, 0] > 50
    assert np.allclose(k.force_z_n[on_r, 0], -0.05 * walk.grf_vertical_n[on_r, 0])
    assert (k.force_z_n[:, 1] >= 0).all()


def test_com_fore_aft_velocity_is_periodic_stride_to_stride(walk):
    k = belt_kinetics(walk.t_s, walk.grf_vertical_n)
    v = com_velocity_m_per_s(walk.t_s, k, MASS)
    hs = walk.heel_strikes_s["r"][1:-1]
    at_hs = np.interp(hs, walk.t_s, v[:, 0])
    # zero net fore-aft impulse per contact: no drift of the COM speed over 20 s ...
    slope = np.polyfit(walk.t_s, v[:, 0], 1)[0]
    assert abs(slope) < 2e-3  # m/s^2; a 1 % impulse imbalance would give ~0.1
    # ... it comes back to about the same speed every stride (stride-time jitter aside) ...
    assert np.std(at_hs) < 0.03
    assert 0.05 < np.ptp(v[:, 0]) < 0.6  # ... and fluctuates within a stride as in walking


def test_hip_moment_is_normative_periodic_and_matches_the_papers_intercept():
    p = np.linspace(0, 1, 1001)
    m = hip_moment_nm_per_kg(p)
    assert m[0] == pytest.approx(m[-1]) and hip_moment_nm_per_kg(np.array([1.05]))[0] == \
        pytest.approx(hip_moment_nm_per_kg(np.array([0.05]))[0])
    assert m.max() == pytest.approx(0.78, abs=0.05) and m.min() == pytest.approx(-0.65, abs=0.02)
    assert 0.45 < p[np.argmin(m)] < 0.55  # flexion peak near 50 % (Winter 1991)
    # mean of the positive (extension) part: the paper's unassisted intercept, 0.361 Nm/kg
    assert m[m > 0].mean() == pytest.approx(0.361, abs=0.01)


def test_total_hip_moment_follows_each_legs_heel_strikes(walk):
    m = total_hip_moment_nm(walk.t_s, walk.heel_strikes_s, MASS)
    for j, leg in enumerate(("r", "l")):
        hs = walk.heel_strikes_s[leg]
        curves = time_normalise(walk.t_s, m[:, j] / MASS, hs)
        np.testing.assert_allclose(curves, hip_moment_nm_per_kg(np.linspace(0, 1, 101))[None, :]
                                   .repeat(len(curves), 0), atol=2e-3)
    frac = stride_fraction(np.array([walk.t_s[0], walk.t_s[-1]]), walk.heel_strikes_s["r"])
    assert ((frac >= 0) & (frac < 1)).all()
