"""The evaluation protocol as data (paper §2.4): conditions and each participant's schedule.

Conditions: five end timings x two peak magnitudes, onset and peak fixed, plus Power-Off
(exoskeleton worn, no actuation) and No-Exo (exoskeleton not worn). Condition ids are file-safe:
``T21-M06`` = end timing 21 %, 0.06 Nm/kg; ``Power-Off``; ``No-Exo``.

Schedule of one participant, one row per segment, in order:

1. standing rest, 5 min (measured: resting metabolic rate);
2. warm-up, ~20 min cycling once through all twelve conditions (not measured);
3. rest before the first block *(choice: every block then starts from rest)*;
4. three blocks of four conditions back-to-back; the first and last of a block last 5 min,
   the others 2 min; each block holds low and high magnitudes, its powered conditions have
   different end timings; the order is random, seeded per participant; Power-Off and No-Exo
   fall in different blocks and No-Exo is first or last of its block (the exoskeleton is
   doffed or donned during the rest) *(choices)*;
5. >= 10 min rest between blocks.

Columns: participant, order, phase (standing_rest|warm_up|rest|block), block (0 outside
blocks), position (1-based in the block), condition, kind, end_timing_pct,
magnitude_nm_per_kg, onset_pct, peak_pct, start_s, duration_s, measured, steady_state_method
(``mean`` = mean of the final 2 min, ``exp`` = exponential asymptote). A real session uses the
same table (`write_schedule` / `read_schedule`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from hipexo.config.defaults import (
    BLOCK_REST_S,
    END_TIMING_LEVELS_PCT,
    LONG_TRIAL_S,
    MAGNITUDE_LEVELS_NM_PER_KG,
    MAX_TEXT_FILE_BYTES,
    N_BLOCKS,
    ONSET_PCT,
    PEAK_PCT,
    SHORT_TRIAL_S,
    STANDING_REST_S,
    STEADY_STATE_WINDOW_S,
    WARMUP_S,
)
from hipexo.errors import InputError
from hipexo.io.paths import input_file

POWER_OFF = "Power-Off"
NO_EXO = "No-Exo"
REFERENCES = (POWER_OFF, NO_EXO)
REST = "Rest"
COLUMNS = [
    "participant", "order", "phase", "block", "position", "condition", "kind",
    "end_timing_pct", "magnitude_nm_per_kg", "onset_pct", "peak_pct", "start_s", "duration_s",
    "measured", "steady_state_method",
]


#: Schedule columns that hold numbers; those in REQUIRED_NUMERIC may not be empty.
NUMERIC_COLUMNS = ("order", "block", "position", "end_timing_pct", "magnitude_nm_per_kg",
                   "onset_pct", "peak_pct", "start_s", "duration_s")
REQUIRED_NUMERIC = ("order", "block", "position", "start_s", "duration_s")
_BOOL = {"true": True, "false": False, "1": True, "0": False, "1.0": True, "0.0": False}


def condition_id(end_timing_pct: float, magnitude_nm_per_kg: float) -> str:
    """File-safe id of a powered condition, e.g. (21, 0.06) -> 'T21-M06'."""
    return f"T{end_timing_pct:g}-M{round(magnitude_nm_per_kg * 100):02d}"


def conditions_table() -> pd.DataFrame:
    """The twelve conditions: ten powered (timing-major order), then Power-Off and No-Exo."""
    rows = [
        {"condition": condition_id(t, m), "kind": "powered", "end_timing_pct": t,
         "magnitude_nm_per_kg": m, "onset_pct": ONSET_PCT, "peak_pct": PEAK_PCT, "worn": True}
        for m in MAGNITUDE_LEVELS_NM_PER_KG for t in END_TIMING_LEVELS_PCT
    ]
    for name, kind, worn in ((POWER_OFF, "power_off", True), (NO_EXO, "no_exo", False)):
        rows.append({"condition": name, "kind": kind, "end_timing_pct": np.nan,
                     "magnitude_nm_per_kg": 0.0, "onset_pct": np.nan, "peak_pct": np.nan,
                     "worn": worn})
    return pd.DataFrame(rows)


def powered_conditions() -> list[str]:
    return conditions_table().query("kind == 'powered'")["condition"].tolist()


def _block_ok(block: list[str], conds: dict[str, tuple]) -> bool:
    """conds: condition -> (kind, magnitude, end timing) (plain tuples: this runs for every
    rejected shuffle, thousands per participant)."""
    powered = [conds[c] for c in block if conds[c][0] == "powered"]
    timings = [t for _, _, t in powered]
    return (
        len({m for _, m, _ in powered}) == len(MAGNITUDE_LEVELS_NM_PER_KG)
        and len(set(timings)) == len(timings)
        and not (POWER_OFF in block and NO_EXO in block)
    )


def block_orders(rng: np.random.Generator, n_blocks: int = N_BLOCKS) -> list[list[str]]:
    """Random blocks obeying the rules above, drawn by rejection from uniform shuffles."""
    table = conditions_table()
    conds = {r.condition: (r.kind, float(r.magnitude_nm_per_kg), float(r.end_timing_pct))
             for r in table.itertuples()}
    names = np.array(table.condition)
    if len(names) % n_blocks:
        raise InputError(f"{len(names)} conditions do not split into {n_blocks} equal blocks")
    size = len(names) // n_blocks
    for _ in range(100_000):
        order = rng.permutation(names).tolist()
        blocks = [order[i * size:(i + 1) * size] for i in range(n_blocks)]
        if not all(_block_ok(b, conds) for b in blocks):
            continue
        for b in blocks:
            if NO_EXO in b[1:-1]:  # move No-Exo to a randomly chosen end of its block
                j = b.index(NO_EXO)
                k = 0 if rng.random() < 0.5 else len(b) - 1
                b[j], b[k] = b[k], b[j]
        return blocks
    raise RuntimeError("no block order satisfies the protocol rules")  # pragma: no cover


def participant_schedule(
    participant: str, seed: int, index: int = 0, time_scale: float = 1.0
) -> pd.DataFrame:
    """The schedule of one participant (columns in `COLUMNS`).

    `seed` and `index` (participant number) seed the block order. `time_scale` multiplies
    every duration: 1.0 is the paper's protocol; smaller values are for tests only.
    """
    if not time_scale > 0:
        raise InputError(f"time scale must be > 0, got {time_scale}")
    rng = np.random.default_rng([int(seed), int(index), 0x5C4ED])
    conds = {r.condition: r for r in conditions_table().itertuples()}  # plain rows: fast lookups
    blocks = block_orders(rng)
    rows: list[dict] = []

    def add(phase, block, position, condition, duration_s, measured):
        c = conds.get(condition)
        method = ""
        if measured:
            method = "mean" if duration_s >= 2.0 * STEADY_STATE_WINDOW_S * time_scale else "exp"
        rows.append({
            "participant": participant, "order": len(rows) + 1, "phase": phase, "block": block,
            "position": position, "condition": condition,
            "kind": c.kind if c is not None else "rest",
            "end_timing_pct": c.end_timing_pct if c is not None else np.nan,
            "magnitude_nm_per_kg": c.magnitude_nm_per_kg if c is not None else 0.0,
            "onset_pct": c.onset_pct if c is not None else np.nan,
            "peak_pct": c.peak_pct if c is not None else np.nan,
            "start_s": sum(r["duration_s"] for r in rows), "duration_s": duration_s,
            "measured": measured, "steady_state_method": method,
        })

    add("standing_rest", 0, 0, REST, STANDING_REST_S * time_scale, True)
    warm = list(conds)
    for condition in warm:
        add("warm_up", 0, 0, condition, WARMUP_S / len(warm) * time_scale, False)
    for b, block in enumerate(blocks, start=1):
        add("rest", 0, 0, REST, BLOCK_REST_S * time_scale, False)
        for pos, condition in enumerate(block, start=1):
            long = pos in (1, len(block))
            add("block", b, pos, condition, (LONG_TRIAL_S if long else SHORT_TRIAL_S) * time_scale,
                True)
    return pd.DataFrame(rows, columns=COLUMNS)


def study_schedule(n_participants: int, seed: int, time_scale: float = 1.0) -> pd.DataFrame:
    """All participants' schedules stacked; participants are P01, P02, ..."""
    if n_participants < 1:
        raise InputError(f"need at least one participant, got {n_participants}")
    return pd.concat(
        [participant_schedule(f"P{i + 1:02d}", seed, i, time_scale) for i in range(n_participants)],
        ignore_index=True,
    )


def check_schedule(schedule: pd.DataFrame) -> list[str]:
    """Every violation of the protocol rules (module docstring), one line each; [] if none."""
    problems: list[str] = []
    conds = conditions_table().set_index("condition")
    scale = None
    for pid, s in schedule.groupby("participant", sort=False):
        s = s.sort_values("order")
        rest = s[s.phase == "standing_rest"]
        if len(rest) != 1 or s.iloc[0].phase != "standing_rest":
            problems.append(f"{pid}: the session must start with one standing rest")
            continue
        scale = rest.duration_s.iloc[0] / STANDING_REST_S
        ends = s.start_s + s.duration_s
        if not np.allclose(s.start_s.to_numpy()[1:], ends.to_numpy()[:-1]):
            problems.append(f"{pid}: segments are not back to back in time")
        warm = s[s.phase == "warm_up"]
        if set(warm.condition) != set(conds.index):
            problems.append(f"{pid}: the warm-up does not cycle through all conditions")
        if not np.isclose(warm.duration_s.sum(), WARMUP_S * scale, rtol=0.25):
            problems.append(f"{pid}: warm-up lasts {warm.duration_s.sum():g} s, not ~20 min")
        trials = s[s.phase == "block"]
        if sorted(trials.condition) != sorted(conds.index):
            problems.append(f"{pid}: blocks do not hold every condition exactly once")
        if trials.block.nunique() != N_BLOCKS:
            problems.append(f"{pid}: {trials.block.nunique()} blocks, not {N_BLOCKS}")
        for b, blk in trials.groupby("block"):
            blk = blk.sort_values("position")
            powered = blk[blk.kind == "powered"]
            if powered.magnitude_nm_per_kg.nunique() < len(MAGNITUDE_LEVELS_NM_PER_KG):
                problems.append(f"{pid} block {b}: lacks low or high magnitude")
            if not powered.end_timing_pct.is_unique:
                problems.append(f"{pid} block {b}: repeats an end timing")
            long = [LONG_TRIAL_S * scale if i in (0, len(blk) - 1) else SHORT_TRIAL_S * scale
                    for i in range(len(blk))]
            if not np.allclose(blk.duration_s, long):
                problems.append(f"{pid} block {b}: first/last must be 5 min, others 2 min")
            if not np.allclose(np.diff(blk.order), 1):
                problems.append(f"{pid} block {b}: conditions are not back to back")
            if NO_EXO in blk.condition.tolist()[1:-1]:
                problems.append(f"{pid} block {b}: No-Exo is not first or last")
        for b in range(2, N_BLOCKS + 1):
            first = trials[trials.block == b].order.min()
            before = s[s.order == first - 1]
            if before.empty or before.phase.iloc[0] != "rest" or \
                    before.duration_s.iloc[0] < BLOCK_REST_S * scale - 1e-9:
                problems.append(f"{pid}: less than 10 min rest before block {b}")
        if trials.groupby("block").condition.apply(
                lambda c: POWER_OFF in set(c) and NO_EXO in set(c)).any():
            problems.append(f"{pid}: Power-Off and No-Exo share a block")
    return problems


def write_schedule(schedule: pd.DataFrame, path: Path) -> Path:
    """Write the schedule table as CSV (the file a real session follows)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # No float_format: pandas writes the shortest text that reads back to the same float
    # (0.06, not %.17g's 0.059999999999999998), so the file is exact and readable.
    schedule.to_csv(path, index=False)
    return path


def read_schedule(path: Path) -> pd.DataFrame:
    """Read a schedule CSV; InputError naming the file when columns are missing."""
    path = Path(path)
    input_file(path, "schedule file", MAX_TEXT_FILE_BYTES)
    try:
        df = pd.read_csv(path, dtype={"participant": str, "condition": str})
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: not a readable CSV ({exc})") from None
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"{path}: schedule lacks columns {missing}")
    for col in NUMERIC_COLUMNS:
        values = pd.to_numeric(df[col], errors="coerce")
        bad = (values.isna() & df[col].notna()) | ~np.isfinite(values.fillna(0.0))
        if col in REQUIRED_NUMERIC:
            bad |= df[col].isna()
        if bad.any():
            k = int(np.flatnonzero(bad.to_numpy())[0])
            raise InputError(f"{path}: column {col} needs a finite number, got "
                             f"{df[col].iloc[k]!r} on data row {k + 1}")
        df[col] = values
    truth = df["measured"].map(lambda v: _BOOL.get(str(v).strip().lower()))
    if truth.isna().any():
        k = int(np.flatnonzero(truth.isna().to_numpy())[0])
        raise InputError(f"{path}: column measured needs True or False, got "
                         f"{df['measured'].iloc[k]!r} on data row {k + 1}")
    twice = df.duplicated(["participant", "order"], keep="first")
    if twice.any():
        r = df[twice].iloc[0]
        raise InputError(f"{path}: participant {r.participant} has order {r.order:g} twice "
                         f"(a row listed twice?)")
    df["steady_state_method"] = df["steady_state_method"].fillna("")
    df["measured"] = truth.astype(bool)
    return df[COLUMNS]
