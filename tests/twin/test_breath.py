"""Breath-by-breath generator: kinetics, timing, noise, RER, labelling, CSV round trip."""

import numpy as np
import pytest

from hipexo.analysis.metabolic import metabolic_power_w, rer
from hipexo.analysis.steady_state import steady_state_exponential
from hipexo.errors import InputError
from hipexo.io.gas import breaths_from_table, read_gas_file
from hipexo.twin.breath import (
    SIMULATED_LABEL,
    model_power_w,
    simulate_breaths,
    write_breath_csv,
)

QUIET = dict(noise_cv=0.0, rer_noise_cv=0.0, drift_cv=0.0, tau_cv=0.0, fast_fraction=0.0)
SCHEDULE = [(0.0, 300.0, 100.0), (300.0, 420.0, 250.0)]


def _power(df):
    return metabolic_power_w(df["vo2_ml_per_min"] / 60.0, df["vco2_ml_per_min"] / 60.0)


def test_model_power_is_the_analytic_step_response():
    t = np.array([0.0, 299.0, 300.0, 342.0, 384.0])
    expected = [100.0, 100.0, 100.0, 250.0 - 150.0 * np.exp(-1.0), 250.0 - 150.0 * np.exp(-2.0)]
    np.testing.assert_allclose(model_power_w(SCHEDULE, t), expected, rtol=1e-12)
    # a gap holds the last level; the initial level relaxes from `initial_power_w`
    gap = [(0.0, 100.0, 100.0), (200.0, 300.0, 200.0)]
    p = model_power_w(gap, np.array([150.0, 242.0]), initial_power_w=50.0)
    p200 = 100.0 - 50.0 * np.exp(-200.0 / 42.0)
    np.testing.assert_allclose(p, [100.0 - 50.0 * np.exp(-150.0 / 42.0),
                                   200.0 + (p200 - 200.0) * np.exp(-1.0)], rtol=1e-12)


def test_noise_free_breaths_carry_exact_power_and_rer():
    df = simulate_breaths(SCHEDULE, 65.3, seed=4, **QUIET)
    t = df["time_s"].to_numpy()
    np.testing.assert_allclose(_power(df), model_power_w(SCHEDULE, t), rtol=1e-12)
    np.testing.assert_allclose(rer(df["vo2_ml_per_min"], df["vco2_ml_per_min"]), 0.85, rtol=1e-12)
    # the estimator recovers the second level exactly, and fits tau = 42 s
    sel = t >= 300.0
    est = steady_state_exponential(t[sel], _power(df)[sel], t0_s=300.0, fit_tau=True)
    assert est.value == pytest.approx(250.0, rel=1e-6)
    assert est.tau_s == pytest.approx(42.0, rel=1e-4)


def test_breath_intervals_mean_3s_with_jitter():
    df = simulate_breaths([(0.0, 3600.0, 200.0)], 70.0, seed=1, **QUIET)
    dt = np.diff(df["time_s"].to_numpy())
    assert dt.mean() == pytest.approx(3.0, rel=0.03)
    assert dt.std() / dt.mean() == pytest.approx(0.20, rel=0.15)
    assert df["time_s"].iloc[0] > 0.0 and df["time_s"].iloc[-1] <= 3600.0


def test_white_noise_and_slow_drift_have_the_requested_sd():
    t_end, level = 5 * 3600.0, 200.0
    noisy = simulate_breaths([(0.0, t_end, level)], 70.0, seed=2, drift_cv=0.0, noise_cv=0.10)
    resid = _power(noisy) / level - 1.0
    assert resid.std() == pytest.approx(0.10, rel=0.08)
    assert abs(np.corrcoef(resid[:-1], resid[1:])[0, 1]) < 0.05  # white: no memory
    drift = simulate_breaths([(0.0, t_end, level)], 70.0, seed=3, noise_cv=0.0, rer_noise_cv=0.0,
                             drift_cv=0.02)
    d = _power(drift) / level - 1.0
    assert d.std() == pytest.approx(0.02, rel=0.3)
    assert np.corrcoef(d[:-1], d[1:])[0, 1] > 0.97  # slow: exp(-3 s / 300 s) = 0.99


def test_rer_about_085_with_breath_scatter():
    df = simulate_breaths([(0.0, 3600.0, 200.0)], 70.0, seed=5)
    r = rer(df["vo2_ml_per_min"], df["vco2_ml_per_min"])
    assert df["vco2_ml_per_min"].sum() / df["vo2_ml_per_min"].sum() == pytest.approx(0.85, abs=0.005)
    assert r.std() == pytest.approx(0.85 * 0.03, rel=0.15)


def test_seeded_and_labelled_simulated():
    a = simulate_breaths(SCHEDULE, 65.3, seed=9)
    b = simulate_breaths(SCHEDULE, 65.3, seed=9)
    c = simulate_breaths(SCHEDULE, 65.3, seed=10)
    assert a.equals(b) and not a.equals(c)
    assert a.attrs["simulated"] is True and a.attrs["label"] == SIMULATED_LABEL
    from hipexo.commands.common import SIMULATED_LABEL as CLI_LABEL

    assert SIMULATED_LABEL == CLI_LABEL


def test_csv_round_trip_keeps_label_mass_and_values(tmp_path):
    df = simulate_breaths(SCHEDULE, 65.3, seed=9)
    path = write_breath_csv(df, tmp_path / "sim.csv")
    head = path.read_text().splitlines()[0]
    assert "SIMULATED" in head
    back = read_gas_file(path)
    assert back.attrs["simulated"] and back.attrs["body_mass_kg"] == 65.3
    assert back.attrs["dropped_rows"] == 0
    np.testing.assert_allclose(back["vo2_ml_per_s"], df["vo2_ml_per_min"] / 60.0, rtol=1e-6)
    np.testing.assert_allclose(back["time_s"], df["time_s"], atol=1e-6)
    direct = breaths_from_table(df)
    assert direct.attrs["simulated"] and direct.attrs["body_mass_kg"] == 65.3
    np.testing.assert_allclose(direct["vco2_ml_per_s"], back["vco2_ml_per_s"], rtol=1e-6)


@pytest.mark.parametrize(
    "segments, message",
    [
        ([], "non-empty"),
        ([(0.0, 10.0, 100.0), (5.0, 20.0, 100.0)], "overlap"),
        ([(10.0, 5.0, 100.0)], "end after"),
        ([(0.0, 10.0, -1.0)], "positive"),
    ],
)
def test_bad_schedules_raise_input_error(segments, message):
    with pytest.raises(InputError, match=message):
        simulate_breaths(segments, 65.3, seed=0)


def test_generator_and_estimator_unbiased_over_500_two_minute_bouts():
    # Full pipeline: 2-min conditions stepping up from an easier level, with the generator's
    # jittered breaths, 10 % white noise and slow drift; net = 270 - 90 W (rest) = 180 W.
    rng = np.random.default_rng(2025)
    walk_w, net_w = 270.0, 180.0
    est = np.empty(500)
    for k in range(500):
        prev = rng.uniform(0.6, 0.95) * walk_w
        df = simulate_breaths([(0.0, 120.0, prev), (120.0, 240.0, walk_w)], 65.0, seed=rng)
        t = df["time_s"].to_numpy()
        sel = t >= 120.0
        est[k] = steady_state_exponential(t[sel], _power(df)[sel], t0_s=120.0).value
    bias = est.mean() - walk_w
    print(f"generator bias {bias:.3f} W = {100 * bias / net_w:.3f} % of net, "
          f"SE {est.std(ddof=1) / np.sqrt(est.size):.3f} W")
    assert abs(bias) < 0.01 * net_w
