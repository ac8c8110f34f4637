"""Metabolic power equations, RER, net power and the one-call trial estimate (hand calculations)."""

import numpy as np
import pandas as pd
import pytest

from hipexo.analysis.metabolic import (
    estimate_metabolic_power,
    metabolic_power_w,
    net_metabolic_power_w_per_kg,
    rer,
    rer_flagged_windows,
    steady_state_exponential,
)
from hipexo.errors import InputError

# 1.2 L/min O2 and 1.0 L/min CO2 = 20 mL/s and 16.667 mL/s
VO2, VCO2 = 1200.0 / 60.0, 1000.0 / 60.0


def test_brockway_by_hand():
    # 16.58 x 20 + 4.51 x 16.6667 = 331.6 + 75.1667
    assert metabolic_power_w(VO2, VCO2) == pytest.approx(406.766667, abs=1e-6)
    assert metabolic_power_w(VO2, VCO2, "brockway") == pytest.approx(331.6 + 75.166667, abs=1e-6)


def test_peronnet_by_hand():
    # 16.89 x 20 + 4.84 x 16.6667 = 337.8 + 80.6667
    assert metabolic_power_w(VO2, VCO2, "peronnet") == pytest.approx(418.466667, abs=1e-6)


def test_weir_against_its_kcal_per_day_form():
    # Weir 1949: EE = (3.941 VO2 + 1.106 VCO2) [L/min] x 1440 kcal/day = 8402.688 kcal/day,
    # x 4184 J/kcal / 86400 s/day = 406.9079 W
    assert metabolic_power_w(VO2, VCO2, "Weir") == pytest.approx(406.907947, abs=1e-6)


def test_vectorised_and_unknown_equation():
    p = metabolic_power_w(np.array([VO2, 2 * VO2]), np.array([VCO2, 2 * VCO2]))
    np.testing.assert_allclose(p, [406.766667, 813.533333], atol=1e-5)
    with pytest.raises(InputError, match="unknown equation"):
        metabolic_power_w(VO2, VCO2, "harris-benedict")


def test_rer_per_breath():
    np.testing.assert_allclose(rer([20.0, 10.0, 0.0], [16.0, 11.0, 1.0]), [0.8, 1.1, np.nan])


def test_rer_flagged_windows_merge_adjacent():
    t = np.arange(0.0, 180.0, 3.0)
    vo2 = np.full(t.size, 20.0)
    vco2 = np.where((t >= 60) & (t < 120), 22.0, 17.0)  # RER 1.1 in 60-120 s, else 0.85
    windows = rer_flagged_windows(t, vo2, vco2)
    assert windows == [{"start_s": 60.0, "end_s": 120.0, "rer_max": pytest.approx(1.1)}]
    assert rer_flagged_windows(t, vo2, np.full(t.size, 17.0)) == []


def test_net_power_by_hand():
    # (403.76 W walking - 91.0 W standing) / 65.3 kg = 4.7896 W/kg
    assert net_metabolic_power_w_per_kg(403.76, 91.0, 65.3) == pytest.approx(312.76 / 65.3)
    with pytest.raises(InputError, match="body mass"):
        net_metabolic_power_w_per_kg(400.0, 90.0, 0.0)


def _table(t, vo2, vco2):
    return pd.DataFrame({"time_s": t, "vo2_ml_per_s": vo2, "vco2_ml_per_s": vco2})


def test_estimate_on_constant_breaths_by_hand():
    t = np.arange(1.0, 300.0, 3.0)
    df = _table(t, np.full(t.size, 20.0), np.full(t.size, 16.0))
    for method in ("mean", "exp"):
        est = estimate_metabolic_power(df, method=method)
        assert est.gross_w == pytest.approx(16.58 * 20 + 4.51 * 16)  # 403.76 W
        assert est.w_per_kg(65.3) == pytest.approx(403.76 / 65.3)
        assert est.rer_mean == pytest.approx(0.8)
    assert estimate_metabolic_power(df, method="mean").breaths == 40  # (178, 298] s: 181..298, every 3 s
    with pytest.raises(InputError, match="unknown method"):
        estimate_metabolic_power(df, method="median")
    with pytest.raises(InputError, match="must be after"):
        estimate_metabolic_power(df, start_s=100.0, end_s=50.0)


def test_power_fit_equals_brockway_of_gas_fits():
    # Brockway is linear, so fitting power equals combining fitted VO2 and VCO2.
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.uniform(2, 4, 50))
    t = t[t <= 120.0]
    vo2 = (10 + 8 * (1 - np.exp(-t / 42))) * (1 + 0.1 * rng.standard_normal(t.size))
    vco2 = 0.85 * vo2 * (1 + 0.03 * rng.standard_normal(t.size))
    est = estimate_metabolic_power(_table(t, vo2, vco2), method="exp", start_s=0.0)
    f_o2 = steady_state_exponential(t, vo2, t0_s=0.0).value
    f_co2 = steady_state_exponential(t, vco2, t0_s=0.0).value
    assert est.gross_w == pytest.approx(16.58 * f_o2 + 4.51 * f_co2, rel=1e-10)
