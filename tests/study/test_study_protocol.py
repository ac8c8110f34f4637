"""The schedule obeys every rule of the paper's protocol (§2.4, DESIGN §10)."""

import numpy as np
import pandas as pd
import pytest

from hipexo.errors import InputError
from hipexo.study.protocol import (
    NO_EXO,
    POWER_OFF,
    check_schedule,
    conditions_table,
    participant_schedule,
    read_schedule,
    study_schedule,
    write_schedule,
)


def test_conditions_are_ten_powered_plus_two_references():
    c = conditions_table()
    powered = c[c.kind == "powered"]
    assert len(c) == 12 and len(powered) == 10
    assert sorted(powered.end_timing_pct.unique()) == [21.0, 28.0, 35.0, 42.0, 49.0]
    assert sorted(powered.magnitude_nm_per_kg.unique()) == [0.06, 0.12]
    assert (powered.onset_pct == 90.0).all() and (powered.peak_pct == 17.0).all()
    assert set(c.condition) - set(powered.condition) == {POWER_OFF, NO_EXO}
    assert not c.set_index("condition").loc[NO_EXO, "worn"]


@pytest.mark.parametrize("seed", [0, 1, 7])
def test_every_rule_holds_hand_checked(seed):
    s = participant_schedule("P01", seed)
    assert check_schedule(s) == []
    # hand checks of the paper's numbers, independent of check_schedule
    assert s.iloc[0].phase == "standing_rest" and s.iloc[0].duration_s == 300.0
    warm = s[s.phase == "warm_up"]
    assert warm.duration_s.sum() == pytest.approx(1200.0) and len(warm) == 12
    trials = s[s.phase == "block"]
    assert len(trials) == 12 and trials.condition.is_unique
    for _, blk in trials.groupby("block"):
        d = blk.sort_values("position").duration_s.tolist()
        assert d == [300.0, 120.0, 120.0, 300.0]
        powered = blk[blk.kind == "powered"]
        assert set(powered.magnitude_nm_per_kg) == {0.06, 0.12}
        assert powered.end_timing_pct.is_unique
    rests = s[s.phase == "rest"]
    assert len(rests) == 3 and (rests.duration_s >= 600.0).all()
    # walking per session: 3 blocks x 14 min = 42 min
    assert trials.duration_s.sum() == 42 * 60
    # segments tile time
    assert np.allclose(s.start_s.iloc[1:].to_numpy(), (s.start_s + s.duration_s).iloc[:-1])
    # 5-min trials use the mean of the final 2 min, 2-min trials the exponential fit
    assert set(trials[trials.duration_s == 300].steady_state_method) == {"mean"}
    assert set(trials[trials.duration_s == 120].steady_state_method) == {"exp"}


def test_orders_are_seeded_random_and_differ_between_participants():
    a = study_schedule(10, seed=0)
    b = study_schedule(10, seed=0)
    pd.testing.assert_frame_equal(a, b)
    orders = {tuple(g[g.phase == "block"].condition) for _, g in a.groupby("participant")}
    assert len(orders) == 10
    assert check_schedule(a) == []
    c = study_schedule(10, seed=1)
    assert not a.condition.equals(c.condition)
    # over many participants every condition appears in every position: the order is random
    many = study_schedule(60, seed=3)
    trials = many[many.phase == "block"]
    positions = trials.groupby("condition").position.unique().apply(set)
    assert positions.pop(NO_EXO) == {1, 4}  # doffed or donned at a block boundary
    assert all(p == {1, 2, 3, 4} for p in positions)
    assert (trials.groupby("condition").block.nunique() == 3).all()
    assert check_schedule(many) == []


def test_checker_catches_broken_schedules():
    s = participant_schedule("P01", 0)
    bad = s.copy()
    i = bad.index[(bad.phase == "rest")][1]
    bad.loc[i, "duration_s"] = 300.0
    bad["start_s"] = np.concatenate([[0.0], np.cumsum(bad.duration_s)[:-1]])
    assert any("10 min rest" in p for p in check_schedule(bad))
    swapped = s.copy()
    t = swapped[swapped.phase == "block"].index
    b1 = t[swapped.loc[t, "block"] == 1]
    swapped.loc[b1, "duration_s"] = swapped.loc[b1, "duration_s"].to_numpy()[::-1] * 0 + 120.0
    assert any("5 min" in p for p in check_schedule(swapped))


def test_time_scale_and_csv_round_trip(tmp_path):
    s = study_schedule(3, seed=2, time_scale=0.1)
    assert check_schedule(s) == []
    assert s[s.phase == "block"].duration_s.max() == pytest.approx(30.0)
    path = write_schedule(s, tmp_path / "schedule.csv")
    back = read_schedule(path)
    pd.testing.assert_frame_equal(back, s, check_dtype=False)
    (tmp_path / "bad.csv").write_text("participant,order\nP01,1\n")
    with pytest.raises(InputError, match="lacks columns"):
        read_schedule(tmp_path / "bad.csv")
    with pytest.raises(InputError):
        participant_schedule("P01", 0, time_scale=0.0)
