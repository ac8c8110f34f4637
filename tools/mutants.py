"""Mutation testing of the control law, the real-time loop, the supervisor, the UDP bridge and
the tracking metrics (`make mutants`).

Runs cosmic-ray, one session per module with a focused test selection, in copies of the
repository (`.mutants/tree-<k>`, one per worker: the mutated files are written to disk, never in
the checkout), with `--workers` cosmic-ray HTTP workers testing mutants in parallel, within a
total time budget; prints killed / survived / equivalent / timeout per module, every survivor,
and the seconds per mutant. Sessions are kept in `.mutants/` (one per module, keyed on a digest
of its source); a second run continues what the budget left pending (a module whose source
changed starts a new session). `.mutants/report.json` holds the counts and timings, and the
markdown table printed at the end is what docs/control.md quotes.

The mutated code runs interpreted (NUMBA_DISABLE_JIT=1): compiling the controller tick anew for
each of hundreds of mutants would take hours, and njit code has Python semantics here (the
only difference, integer and float division by zero, never occurs in these modules: each
division is by a validated positive parameter or guarded). `make test` runs the same tests
compiled. The property tests run with fewer examples (HIPEXO_PROPERTY_EXAMPLES) and after the
deterministic tests: pytest stops at the first failure (-x), so a mutant costs the start-up
plus the tests up to the first that kills it, and only survivors run everything.

Not mutated: control/state.py (array layout constants: a mutant aliases two slots, which the
layout's own use exposes or leaves equivalent) and control/jit_cache.py (covered by
tests/control/test_jit_cache.py, whose subprocesses must compile for real).

A survivor that no input can tell apart from the original is listed in EQUIVALENT with the
argument (also in docs/control.md); the report counts it as equivalent, not survived.

    python tools/mutants.py [--budget-s 1800] [--workers 2] [--only safety.py ...]
                            [--recheck] [--report]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / ".mutants"

P = "tests/control/test_safety_properties.py"
B = "tests/control/test_boundaries.py"
C = "tests/control/test_controller.py"


def _nodes(path: str, *names: str) -> list[str]:
    """Tests of one file in this order (pytest keeps the order of node ids it is given, not of
    a file it is given whole)."""
    return [f"{path}::{n}" for n in names]


#: the cross-checks' tests: their arithmetic by hand (tenths of a second) before the twin's
#: walks and lies (seconds each)
X_HAND = _nodes(
    "tests/control/test_crosscheck.py",
    "test_the_chain_model_starts_balanced_at_the_first_taut_reading_and_predicts_the_stretch",
    "test_the_offset_follows_the_load_cell_no_faster_than_its_rate",
    "test_mismatch_latches_after_exactly_n_ticks_beyond_the_tolerance",
    "test_unanswered_needs_the_limit_the_travel_and_no_rise",
    "test_a_frozen_reading_needs_n_fresh_samples_and_the_stretch_moving",
    "test_wiring_counts_heel_strikes_in_the_upper_half_of_the_hip_range",
    "test_the_torque_step_limit_by_hand",
    "test_a_device_without_encoders_faults_while_the_cross_check_is_on",
    "test_after_a_reset_nothing_is_commanded_until_a_fresh_sample",
    "test_an_early_heel_strike_spreads_the_torque_step_over_ticks",
    "test_steady_two_second_strides_arm_and_never_fault",
    "test_before_the_start_the_creep_follows_the_load_cell_and_the_offset_keeps_it",
    "test_a_command_window_that_took_up_slack_starts_again_at_the_first_taut_reading",
    "test_the_model_starts_only_inside_its_band_edges_included",
    "test_before_the_start_a_negative_or_small_reading_is_no_creep_force",
    "test_the_offset_follows_a_reading_of_exactly_the_taut_force",
    "test_a_prediction_not_yet_there_restarts_the_mismatch_count",
    "test_a_reading_still_while_motor_and_hip_cancel_is_not_frozen",
    "test_wiring_judges_from_the_second_heel_strike_and_resets_its_counts",
    "test_swapped_needs_n_bad_heel_strikes_in_a_row_at_the_other_hips_flexion",
)
X_TWIN = _nodes(
    "tests/control/test_crosscheck.py",
    "test_reading_hip_angles_with_the_wrong_sign_refuses_to_arm",
    "test_grf_channels_swapped_at_setup_never_arm",
    "test_grf_channels_swapped_mid_walk_latch_at_the_next_heel_strike",
    "test_strides_shorter_than_the_estimator_accepts_never_arm_and_never_fault",
    "test_a_lying_load_cell_latches_and_the_true_force_stays_below_the_fuse",
    "test_without_the_cross_check_the_same_lie_drives_the_true_force_past_the_fuse",
    "test_no_false_fault_on_normal_walking",
    "test_no_false_fault_when_the_wearer_differs_from_the_model",
    "test_a_device_held_still_while_the_wearer_walked_starts_without_a_false_fault",
    "test_a_cable_slack_by_the_hips_whole_range_is_taken_up_without_a_false_fault",
    "test_load_cells_unplugged_from_the_start_latch_unanswered_before_the_fuse",
)
#: module -> focused tests (pytest arguments), fastest first so that -x stops early; the
#: property tests last (each takes seconds, the others tenths)
MODULES = {  # in the order they run: what a budget leaves pending comes last
    "src/hipexo/control/safety.py": [B, "tests/control/test_safety.py", *X_HAND, P,
                                     "-k", "not storm and not window"],
    "src/hipexo/control/phase.py": [B, "tests/control/test_phase.py", "tests/control/test_safety.py",
                                    *X_HAND, P, "-k", "not window"],
    "src/hipexo/control/pid.py": [B, "tests/control/test_pid.py", C, P,
                                  "-k", "not storm and not window"],
    "src/hipexo/control/force.py": ["tests/control/test_force.py", "tests/control/test_safety.py"],
    "src/hipexo/control/profile.py": ["tests/control/test_profile.py", B, C, P,
                                      "-k", "window or not properties"],
    "src/hipexo/control/config.py": ["tests/control/test_config_bounds.py", B,
                                     "tests/control/test_profile.py", C,
                                     "tests/control/test_safety.py", "tests/control/test_phase.py",
                                     "tests/control/test_pid.py", "tests/control/test_limits.py",
                                     *X_HAND],
    "src/hipexo/analysis/tracking.py": ["tests/analysis/test_tracking.py"],
    "src/hipexo/analysis/zero_lag.py": ["tests/analysis/test_zero_lag.py",
                                        "tests/analysis/test_tracking.py"],
    "src/hipexo/control/chain.py": ["tests/control/test_chain.py", "tests/twin/test_actuator.py", *X_HAND,
                                    *X_TWIN],
    "src/hipexo/control/limits.py": ["tests/control/test_limits.py",
                                     "tests/control/test_config_bounds.py"],
    "src/hipexo/control/crosscheck.py": [*X_HAND, B, *X_TWIN],
    "src/hipexo/control/controller.py": [B, "tests/control/test_safety.py", C,
                                         "tests/control/test_phase.py", *X_HAND, P, *X_TWIN],
    # the fake clocks' exact tests first, then the real-time ones (seconds)
    "src/hipexo/runtime/loop.py": ["tests/runtime/test_loop_pacing.py",
                                   "tests/runtime/test_rt_loop.py"],
    "src/hipexo/runtime/supervisor.py": ["tests/runtime/test_supervisor.py"],
    "src/hipexo/runtime/worker.py": ["tests/runtime/test_supervisor.py"],
    "src/hipexo/optimize/cmaes.py": ["tests/optimize/test_optimizers.py", "tests/optimize/test_trend_and_prior.py"],
    # last: issue 26 rewrites its handshake
    "src/hipexo/device/udp.py": ["tests/device/test_udp_exact.py", "tests/device/test_udp.py",
                                 "tests/device/test_bridge_auth.py"],
}

_I_MAX = "p[S.P_I_MAX] = self.v_max_m_per_s / p[S.P_KI] if p[S.P_KI] > 0 else 0.0"
_INPUTS = "self._inputs: tuple = (np.zeros(2), np.zeros(2), np.zeros(2))"
_RESHAPE = "y = sosfiltfilt_rows(sos, rows.reshape(-1, rows.shape[-1]), zi=zi)"
_LIBC = 'libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)'
_SLACK = "return libc.prctl(29, ctypes.c_ulong(ns), 0, 0, 0) == 0  # 29 = PR_SET_TIMERSLACK"
_CODE = 'code = np.asarray(signals.get(f"fault_{leg}", np.zeros(0)), dtype=np.int64)'
_THR = ("return float(_crossings_after_peak(np.asarray(mean_nm, float), "
        "np.array([threshold]))[1][0])")
#: Survivors argued equivalent: (module file, original line, mutated line) -> why. Keyed on the
#: source text of the mutation (not line numbers or occurrence, which shift with any edit).
#: The mutants still run; the report counts one that survives as equivalent and warns when a
#: listed mutant is killed (the argument was wrong or the code changed).
EQUIVALENT = {
    ('cmaes.py', '"verb_log": 0, "verb_disp": 0, "CMA_diagonal": False}', '"verb_log": 1, "verb_disp": 0, "CMA_diagonal": False}'):
        'verbose -9 silences pycma whatever verb_log and verb_disp say (each guards the same silence; test_cma_learns_a_full_covariance_and_is_silent)',
    ('cmaes.py', '"verb_log": 0, "verb_disp": 0, "CMA_diagonal": False}', '"verb_log": -1, "verb_disp": 0, "CMA_diagonal": False}'):
        'verbose -9 silences pycma whatever verb_log and verb_disp say (each guards the same silence; test_cma_learns_a_full_covariance_and_is_silent)',
    ('cmaes.py', '"verb_log": 0, "verb_disp": 0, "CMA_diagonal": False}', '"verb_log": 0, "verb_disp": 1, "CMA_diagonal": False}'):
        'verbose -9 silences pycma whatever verb_log and verb_disp say (each guards the same silence; test_cma_learns_a_full_covariance_and_is_silent)',
    ('cmaes.py', '"verb_log": 0, "verb_disp": 0, "CMA_diagonal": False}', '"verb_log": 0, "verb_disp": -1, "CMA_diagonal": False}'):
        'verbose -9 silences pycma whatever verb_log and verb_disp say (each guards the same silence; test_cma_learns_a_full_covariance_and_is_silent)',
    ('cmaes.py', 'n_mirr = {"none": 0.0, "pycma": 1.0, "all": float(lam // 2) if lam >= 4 else 1.0}[mirrors]', 'n_mirr = {"none": 0.0, "pycma": 1.0, "all": float(lam // 2) if lam >= 3 else 1.0}[mirrors]'):
        "at lambda 3, lambda // 2 is 1 pair, pycma's own count there",
    ('cmaes.py', 'def __init__(self, space: Space, seed: int = 0, sigma0: float = D.OPTIMIZE_CMA_SIGMA0,', 'def __init__(self, space: Space, seed: int = 1, sigma0: float = D.OPTIMIZE_CMA_SIGMA0,'):
        "the default seed's value: any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'def __init__(self, space: Space, seed: int = 0, sigma0: float = D.OPTIMIZE_CMA_SIGMA0,', 'def __init__(self, space: Space, seed: int = -1, sigma0: float = D.OPTIMIZE_CMA_SIGMA0,'):
        "the default seed's value: any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'self._rng_state = np.random.RandomState(self.seed + 1).get_state()', 'self._rng_state = np.random.RandomState(self.seed + 2).get_state()'):
        "any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 2, "verbose": -9,'):
        "any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'self._rng_state = np.random.RandomState(self.seed + 1).get_state()', 'self._rng_state = np.random.RandomState(self.seed + 0).get_state()'):
        "any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 0, "verbose": -9,'):
        "any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'self._rng_state = np.random.RandomState(self.seed + 1).get_state()', 'self._rng_state = np.random.RandomState(self.seed - 1).get_state()'):
        "any seed is as valid (the offsets only keep pycma's and the optimiser's streams apart)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": - 10,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": - 8,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": 9,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": ~9,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": not 9,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": -9,', 'opts = {"bounds": [0.0, 1.0], "seed": self.seed + 1, "verbose": +9,'):
        "pycma's verbosity: __init__ prints into a discarded buffer, and verb_disp and verb_log 0 keep ask and tell silent (test_cma_learns_a_full_covariance_and_is_silent)",
    ('cmaes.py', 'x0, stds = space.repair(mean), np.clip(sd, 0.02, 0.5) / sigma0', 'x0, stds = space.repair(mean), np.clip(sd, 0.02, 1.5) / sigma0'):
        'pycma caps every std at a third of the box (maxstd_boundrange), below either ceiling',
    ('cmaes.py', 'lam = int(popsize or 4 + int(3 * np.log(max(space.dim, 2))))', 'lam = int(popsize or 4 + int(3 * np.log(max(space.dim, 3))))'):
        'at 1 and 2 parameters both give 3 mirrored pairs (lambda 6 or 7); from 3 on the same',
    ('cmaes.py', 'opts["CMA_stds"] = list(stds) + ([1.0] if space.dim == 1 else [])', 'opts["CMA_stds"] = list(stds) + ([ 2.0] if space.dim == 1 else [])'):
        "the step of the 1-D space's dummy coordinate, which nothing reads",
    ('cmaes.py', 'self._given = 0', 'self._given = 1'):
        # equivalent in __init__ only; the same text in _new_generation is killed (reported so)
        'the batch is empty: the first ask draws a generation and sets it to 0',
    ('cmaes.py', 'self._batch, self._given, self._values, self._times = [], 0, [], []', 'self._batch, self._given, self._values, self._times = [], 1, [], []'):
        'the batch is empty: the next ask draws a generation and sets it to 0',
    ('cmaes.py', 'for _ in range(50):', 'for _ in range( 51):'):
        'the redraw cap bounds a loop that ends at the first feasible draw (a few draws in practice)',
    ('cmaes.py', 'for _ in range(50):', 'for _ in range( 49):'):
        'the redraw cap bounds a loop that ends at the first feasible draw (a few draws in practice)',
    ('cmaes.py', 'if self.space.feasible(np.clip(self._x(z), 0, 1)):', 'if self.space.feasible(np.clip(self._x(z), -1, 1)):'):
        "pycma's draws already lie in the box: the clip is a guard",
    ('cmaes.py', 'if self.space.feasible(np.clip(self._x(z), 0, 1)):', 'if self.space.feasible(np.clip(self._x(z), 0, 2)):'):
        "pycma's draws already lie in the box: the clip is a guard",
    ('cmaes.py', 'break', 'continue'):
        'on a feasible draw the loop then runs on without drawing: the same z',
    ('cmaes.py', 'z = self.es.ask(1)[0]', 'z = self.es.ask(1)[ -1]'):
        'a draw of the same distribution (another sample)',
    ("controller.py", "ramp = min(max(ramp, 0.0), 1.0)", "ramp = min(max(ramp, 0.0), 2.0)"):
        "the ramp 1 - (t - t0)/d exceeds 1 only when t < t0, and the ramp starts on a tick"
        " whose clock is good, so any later unfaulted tick has t >= t0",
    **{("controller.py", "legs[:, S.L_REJECT_RUN] = 0.0", f"legs[:, S.L_REJECT_RUN] = {v}"):
       "after a reset the stride estimate is empty (no accepted stride, buffer position 0), so"
       " the restart that a rejection run triggers changes nothing whether it comes after 2, 3"
       " or 4 rejections, and the first accepted stride sets the run to 0"
       for v in ("-1.0", "1.0")},
    **{("controller.py", f"{o}shared[S.S_RAMP_PENDING] = 0.0", f"{o}shared[S.S_RAMP_PENDING] = -1.0"):
       "the flag is only ever compared with 1.0: 0 and -1 both mean no ramp pending"
       for o in ("", "self.")},
    ("controller.py", "ramp = min(max(ramp, 0.0), 1.0)", "ramp = min(max(ramp, -1.0), 1.0)"):
        "the ramp is used only through level x ramp > 0 (and inside it): a negative ramp fails"
        " that gate exactly as 0 does",
    **{("controller.py", "if level * ramp > 0.0:", m):
       "level and ramp are >= 0, so at level x ramp = 0 the mutant evaluates the profile"
       " (finite, >= 0, as is any cross-fade of two profiles) and multiplies it by 0: the same"
       " +0.0 torque" for m in ("if level * ramp >= 0.0:", "if level * ramp > -1.0:")},
    ("controller.py", "legs[i, S.L_FADE_DUR] = t_est if ready else 0.0",
     "legs[i, S.L_FADE_DUR] = t_est if ready else -1.0"):
        "a fade duration of -1 fails the gate `> 0` exactly as 0 does: no fade",
    ("controller.py", "w = max(w, 0.0)", "w = max(w, -1.0)"):
        "w < 0 needs a tick before the fade's start: the fade starts at a tick's own time,"
        " later unfaulted ticks are later (a start on a faulted tick is followed by faulted"
        " ticks until reset_faults, which ends the fade), and a faulted tick's torque is 0",
    ("controller.py", "if w < 1.0:", "if w <= 1.0:"):
        "at w = 1 the cross-fade gives 1 x tau + 0 x tau_old = tau exactly, as when skipped",
    **{("controller.py", "legs[:, S.L_INTEG] = 0.0", f"legs[:, S.L_INTEG] = {v}"):
       "after reset_faults assistance is off (no accepted stride), so the next tick passes 0"
       " to the PID instead of the stored integral and stores 0 (or the fault branch does):"
       " the value set here is overwritten before it is ever read" for v in ("1.0", "-1.0")},
    **{("controller.py", _INPUTS, m): "the inputs stored for snapshot() before the first tick:"
       " it reads only their entries 0 and 1, zeros in arrays of 2 or 3" for m in (
           _INPUTS.replace("(np.zeros(2), np.zeros(2)", "(np.zeros( 3), np.zeros(2)"),
           _INPUTS.replace("(2), np.zeros(2), np.zeros(2)", "(2), np.zeros( 3), np.zeros(2)"),
           _INPUTS.replace("np.zeros(2))", "np.zeros( 3))"))},
    ("controller.py", "shared[S.S_FADE_PENDING] = 0.0", "shared[S.S_FADE_PENDING] = -1.0"):
        "the flag is only ever compared with 1.0: 0 and -1 both mean no fade pending",
    **{("controller.py", "if legs[i, S.L_FADE_DUR] > 0.0:", m):
       "fade durations are >= 0; a zero one (set_profile before the estimate exists) with the"
       " fade's start at or before the tick (or -inf after a reset, or NaN) gives w = +inf or"
       " NaN, so `w < 1` is false and the new profile holds, as when the fade is skipped"
       for m in ("if legs[i, S.L_FADE_DUR] >= 0.0:", "if legs[i, S.L_FADE_DUR] > -1.0:")},
    **{("controller.py", "legs[:, S.L_FAULT_T] = 0.0", f"legs[:, S.L_FAULT_T] = {v}"):
       "the fault time is read (fault_reason) only while a fault is latched, and latching"
       " writes it first" for v in ("1.0", "-1.0")},
    **{("controller.py", "legs[:, S.L_LEVEL] = 0.0", f"legs[:, S.L_LEVEL] = {v}"):
       "after reset_faults no stride is accepted, so the next tick writes level 0 before the"
       " level is read (it is read only once the estimate is ready)" for v in ("1.0", "-1.0")},
    ("controller.py", "self.shared[S.S_RAMP_DUR] = max(float(duration_s), 0.0)",
     "self.shared[S.S_RAMP_DUR] = max(float(duration_s), -1.0)"):
        "the tick divides by max(duration, 1e-9), so a stored -1 or 0 both give 1e-9: the same"
        " ramp for every input",
    **{("config.py", _I_MAX, _I_MAX.replace(a, b)):
       "with Ki = 0 the integral term Ki x integral is 0 whatever the clamp: no output changes"
       " (the integral stays finite: |e| < 1100 N for 1 ms per tick, and it is reset whenever"
       " assistance is off); only the inert integral state differs"
       for a, b in (("else 0.0", "else -1.0"), ("else 0.0", "else 1.0"))},
    ("config.py", "fuse_n: float = Field(D.SOFTWARE_FUSE_N, gt=0.0)",
     "fuse_n: float = Field(D.SOFTWARE_FUSE_N, gt= 1.0)"):
        "the profile rule needs the fuse above its 30 N margin (the flexion springs' torque"
        " through the lever added): a fuse in (0, 1] N is refused either way",
    **{("config.py", "p[S.P_XC_TAUT_N] = max(D.CROSSCHECK_TAUT_N, 1.0)",
        f"p[S.P_XC_TAUT_N] = max(D.CROSSCHECK_TAUT_N, {v})"):
       "CROSSCHECK_TAUT_N is the 5 N pretension: its maximum with 0, 1 or 2 N is 5 N (the"
       " floor guards a pretension constant set to 0)" for v in ("2.0", "0.0")},
    ("config.py", "slope = 0.0", "slope = -1.0"):
        "each side's slope pi M / (2 W) is >= 0 (magnitudes are >= 0, spans > 0): its maximum"
        " with 0 or with -1 is the same",
    # -- runtime/loop.py
    ("loop.py", _LIBC, _LIBC.replace("use_errno=True", "use_errno=False")):
        "errno is never read (ctypes.get_errno is not called): keeping a copy of it or not"
        " changes nothing",
    ("loop.py", "*,", "/,"):
        "RealtimeLoop's keyword-only marker made positional-only (for `tick` alone): every"
        " call passes the options by keyword, which both allow",
    ("loop.py", "elif spin > spin_min:", "elif spin >= spin_min:"):
        "at the minimum the mutant also counts calm ticks and narrows to max(min - 25 us, min)"
        " = min: the margin is the same, and a widening resets the count before it is used",
    **{("loop.py", _SLACK, _SLACK.replace("ns), 0, 0, 0)", m)):
       "PR_SET_TIMERSLACK reads only its second argument; the kernel ignores the other three"
       " (the tests read the slack back with PR_GET_TIMERSLACK)"
       for m in ("ns), -1, 0, 0)", "ns), 1, 0, 0)", "ns), 0, 1, 0)", "ns), 0, 0, 1)",
                 "ns), 0, 0, -1)", "ns), 0, -1, 0)")},
    ("loop.py", "self.spin_max_ns = int(round(max(spin_max_s, 0.0) * 1e9))",
     "self.spin_max_ns = int(round(max(spin_max_s, -1.0) * 1e9))"):
        "the cap is used only as max(cap, spin) with spin >= 0: a negative cap gives spin as 0"
        " does (a fixed margin)",
    ("loop.py", "def stop(self, after_s: float = 0.0) -> None:",
     "def stop(self, after_s: float = -1.0) -> None:"):
        "stop() takes max(after_s, 0): a default of -1 stops after the running tick as 0 does",
    **{("loop.py", "spin_min, spin_max, calm = spin, max(self.spin_max_ns, spin), 0",
        f"spin_min, spin_max, calm = spin, max(self.spin_max_ns, spin), {v}"):
       "the calm count is read only while the margin is above its minimum, which it gets to"
       " only by widening, and widening sets the count to 0: its first value is never read"
       for v in ("-1", "1")},
    ("loop.py", "extra = int(round(max(after_s, 0.0) / self.period_s))",
     "extra = int(round(max(after_s, -1.0) / self.period_s))"):
        "a stop tick at or before the running tick stops after it, however far before: a"
        " negative after_s that reaches the loop stops it as 0 does",
    # -- runtime/supervisor.py
    ("supervisor.py", "*,", "/,"):
        "supervise's keyword-only marker made positional-only (for spec and log_path): every"
        " call passes the options by keyword, which both allow",
    ("supervisor.py", _CODE, _CODE.replace("np.zeros(0)", "np.zeros( 1)")):
        "a log without a leg's fault column read as one zero or as none: neither has a"
        " non-zero code, so neither gives an event",
    ("supervisor.py", "prev = np.r_[0, code[:-1]]", "prev = np.r_[ -1, code[:-1]]"):
        "fault codes are >= 0: the first tick's code is an event exactly when it is non-zero,"
        " compared with 0 or with -1",
    **{("supervisor.py", "first = k0 + int(hits[0]) if hits.size else -1",
        f"first = k0 + int(hits[0]) if hits.size else {m}"):
       "-1 and -2 both mean never: each use of `first` asks first >= 0 first"
       for m in ("- 2", "~1")},
    ("worker.py", "return self._results[0] if self._results else None",
     "return self._results[ -1] if self._results else None"):
        "the control thread appends its one result: index 0 and -1 are the same",
    **{("worker.py", "self._proc.wait(5.0)", f"self._proc.wait( {m})"):
       "the wait after SIGKILL, which ends a process at once: a bound of 4, 5 or 6 s is never"
       " reached" for m in ("4.0", "6.0")},
    ("supervisor.py", "if not t0_known and block.record.header[3]:",
     "if not t0_known or block.record.header[3]:"):
        "before the loop starts the mutant writes the placeholder's own 0 once, after it the"
        " start time at each status: the attribute reads the same at every moment",
    ("supervisor.py", "t0_known = True", "t0_known = False"):
        "the loop's start time, once known, never changes: writing it again at each status"
        " leaves the same attribute",
    ("udp.py", "if hs is not None and self._last_frame is None:  # a session is bound once a frame came",
     "if hs is not None or self._last_frame is None:  # a session is bound once a frame came"):
        "a CHALLENGE decodes only on a keyed bridge before its first frame (without a key it is"
        " corrupt; after the first frame the receive keys hold only the frame key): there both"
        " conditions are true, and `and` and `or` agree",
    **{("crosscheck.py", "if k_cr < 1e12:", m):
       "k_cr is the creep stiffness, ~1 kN/m, or inf for none (config: `or math.inf`): no"
       " value lies between 999999999999 and 1000000000001"
       for m in ("if k_cr < 1000000000001.0:", "if k_cr < 999999999999.0:", "if k_cr <= 1e12:")},
    ("crosscheck.py", "tol = params[S.P_XC_ABS_N] + params[S.P_XC_REL] * max(f_pred, 0.0)",
     "tol = params[S.P_XC_ABS_N] + params[S.P_XC_REL] * max(f_pred, -1.0)"):
        "the prediction is solve_force's root, >= 0 by its first line (a NaN one returns"
        " before): its maximum with 0 or -1 is itself",
    ("chain.py", "if total_m <= 0.0:", "if total_m < 0.0:"):
        "at zero stretch the quadratic's root is u = 2 k_l 0 / (2b) = 0 and F = k_l (0 - 0) = 0:"
        " the early return gives the same 0",
    ("udp.py", "if d <= 0:", "if d < 0:"):
        "(the resync count) a frame of the same number (d = 0) never gets here: the test"
        " before counts it out of order, since 0 > -RESYNC_BEHIND",
    ("udp.py", "if addr[:2] != self.remote:", "if addr[: 3] != self.remote:"):
        "the bridge's socket is AF_INET: every sender address is a (host, port) pair, whose"
        " first two and first three items are the same",
    **{("udp.py", "self.sock.recvfrom(2048)", f"self.sock.recvfrom( {n})"):
       "resync only drops what is queued: a UDP read takes one whole datagram whatever its"
       " buffer, and nothing read is used" for n in ("2047", "2049")},
    ("udp.py", "data, addr = self.sock.recvfrom(2048)", "data, addr = self.sock.recvfrom( 2049)"):
        "every datagram of the protocol has an exact size of a few hundred bytes at most"
        " (protocol._SIZES): a longer one is corrupt whether the read cuts it at 2048 or 2049"
        " bytes",
    ("udp.py", "*,", "/,"):
        "UdpDevice's keyword-only marker made positional-only (for host and port): every call"
        " passes the options by keyword, which both allow",
    ("udp.py", "self.rtt_max_ms = 0.0", "self.rtt_max_ms = -1.0"):
        "round trips are differences of a monotonic clock, >= 0: their maximum with 0 or -1 is"
        " the same, and before the first one the stats report None",
    ("udp.py", "self._sent_ns[self._seq % _SENT_SLOTS] = 0  # a command sets its own send time after",
     "self._sent_ns[self._seq % _SENT_SLOTS] = -1  # a command sets its own send time after"):
        "the slot is read only as `sent > 0`: 0 and -1 both mean not one of our commands",
    ("udp.py", "if d <= 0:", "if d <= -1:"):
        "(the resync count) a frame of the same number (d = 0) never gets here: the test"
        " before counts it out of order, since 0 > -RESYNC_BEHIND",
    ("tracking.py", _THR, _THR.replace("[1][0]", "[1][ -1]")):
        "the crossings array has one entry (one threshold): its index 0 and -1 are the same",
    ("tracking.py", "below = np.nonzero(ext[k:] < level)[0]",
     "below = np.nonzero(ext[k:] < level)[ -1]"):
        "np.nonzero of a 1-D array is a tuple of one array: its index 0 and -1 are the same",
    **{("tracking.py", _RESHAPE, _RESHAPE.replace(a, b)):
       "numpy takes any negative size in reshape as the one to infer: -2 works as -1"
       for a, b in (("reshape(-1,", "reshape(- 2,"), ("reshape(-1,", "reshape(~1,"))},
    ("tracking.py", "for k in range(1, x.size):", "for k in range( 0, x.size):"):
        "the extra first step adds x0^2 (t[0] - t[-1]) to the running integral from its first"
        " entry on, so every entry moves by the same constant: the stride energies are"
        " differences of two entries",
    ("tracking.py", "for a in (sos, zi):", "for a in []:"):
        "the write flags only guard the private cache: the cached arrays are only read (by the"
        " compiled filter), so leaving them writable changes no result",
    ("tracking.py", "a.setflags(write=False)  # shared by the cache",
     "a.setflags(write=True)  # shared by the cache"):
        "the cached coefficients are only read (by the compiled filter): nothing outside the"
        " private cache writes to them either way",
}

# Operators: arithmetic swaps (+/-, */÷), comparison boundaries and negations, numbers +-1,
# booleans, unary operators, loops that do not run. The other binary replacements (bit
# operations, powers, shifts on floats) mostly fail at once and would triple the run.
FILTERS = """
[cosmic-ray.filters.operators-filter]
exclude-operators = [
  "core/ReplaceBinaryOperator_(?!(Add_Sub|Sub_Add|Mul_Div|Div_Mul)$).*",
  "core/ReplaceComparisonOperator_(?!(Lt_LtE|LtE_Lt|Gt_GtE|GtE_Gt|Eq_NotEq|NotEq_Eq|Lt_GtE|GtE_Lt|LtE_Gt|Gt_LtE)$).*",
  "core/RemoveDecorator",
  "core/ExceptionReplacer",
]
"""



PYTEST = "-m pytest -x -q -p no:cacheprovider -p no:xdist -p no:anyio"  # plugins not needed


def _tree(k: int) -> Path:
    return WORK / f"tree-{k}"


def _copy_trees(workers: int, name: str | None = None) -> Path:
    """Fresh copies of the tracked sources and tests (what a mutant may touch is only here)."""
    dests = [WORK / name] if name else [_tree(k) for k in range(workers)]
    for old in [WORK / name] if name else WORK.glob("tree-[0-9]*"):
        if old.exists():
            shutil.rmtree(old)
    for dest in dests:
        for part in ("src", "tests", "docs", "pyproject.toml"):
            src = ROOT / part
            if src.is_dir():
                shutil.copytree(src, dest / part, ignore=shutil.ignore_patterns("__pycache__"))
            else:
                shutil.copy2(src, dest / part)
    return dests[0]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_workers(workers: int, env: dict) -> tuple[list, list[str]]:
    """One `cosmic-ray http-worker` per tree copy (each mutates and tests in its own copy)."""
    procs, urls = [], []
    for k in range(workers):
        port = _free_port()
        wenv = {**env, "PYTHONPATH": str(_tree(k) / "src")}
        procs.append(subprocess.Popen(
            ["cosmic-ray", "http-worker", "--port", str(port)], cwd=_tree(k), env=wenv,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        urls.append(f"http://127.0.0.1:{port}")
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1.0).close()
                break
            except OSError:
                time.sleep(0.2)
    return procs, urls


def _descendants(pid: int) -> list[int]:
    """Every process below `pid` (Linux /proc): the tests run in sessions of their own."""
    try:
        kids = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    except OSError:
        return []
    return [d for k in map(int, kids) for d in (k, *_descendants(k))]


def _stop(procs: list) -> None:
    """End the workers and the tests they are running."""
    for p in procs:
        for pid in (*_descendants(p.pid), p.pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        p.wait()


def _session(module: str, timeout_s: float, urls: list[str]) -> tuple[Path, Path]:
    name = Path(module).stem
    # the digest of the copy that is mutated (the checkout may change during a run)
    digest = hashlib.sha256((_tree(0) / module).read_bytes()).hexdigest()[:12]
    tests = " ".join(MODULES[module])
    cmd = f"{sys.executable} {PYTEST} {tests}"
    config = WORK / f"{name}.toml"
    db = WORK / f"{name}-{digest}.sqlite"
    config.write_text(
        "[cosmic-ray]\n"
        f'module-path = "{module}"\n'
        f"timeout = {timeout_s}\n"
        "excluded-modules = []\n"
        f"test-command = {json.dumps(cmd)}\n"
        '[cosmic-ray.distributor]\nname = "http"\n'
        f"[cosmic-ray.distributor.http]\nworker-urls = {json.dumps(urls)}\n" + FILTERS
    )
    if not db.exists():
        for old in WORK.glob(f"{name}-*.sqlite"):
            old.unlink()
        subprocess.run(["cosmic-ray", "init", str(config), str(db)], cwd=_tree(0), check=True)
        subprocess.run(["cr-filter-operators", str(db), str(config)], cwd=_tree(0), check=True)
        # `# pragma: no mutate` marks a line whose mutants are argued equivalent beside it
        subprocess.run(["cr-filter-pragma", str(db)], cwd=_tree(0), check=True)
        _skip_decorators(db, _tree(0) / module)
    return config, db


def _skip_decorators(db: Path, source: Path) -> None:
    """Mark mutants of decorator lines (`@njit(cache=True, ...)`) as equivalent: caching and
    the numba options do not change what the function computes (and are no-ops here)."""
    lines = source.read_text().splitlines()
    con = sqlite3.connect(db)
    rows = con.execute("SELECT job_id, start_pos_row FROM mutation_specs").fetchall()
    done = {r[0] for r in con.execute("SELECT job_id FROM work_results")}
    for job, row in rows:
        if job not in done and lines[row - 1].lstrip().startswith("@"):
            con.execute("INSERT INTO work_results (worker_outcome, output, job_id) VALUES "
                        "('skipped', 'equivalent: decorator argument', ?)", (job,))  # fmt: skip
    con.commit()
    con.close()


def _forget(db: Path, survivors: bool = True) -> None:
    """Drop the timeouts (and the survivors) from a session so that they are tested again."""
    con = sqlite3.connect(db)
    con.execute("DELETE FROM work_results WHERE output = 'timeout'"
                + (" OR test_outcome = 'SURVIVED'" if survivors else ""))
    con.commit()
    con.close()


def _diff_lines(diff: str) -> tuple[str, str]:
    """(original, mutated) source line of a cosmic-ray diff, stripped."""
    minus = [x[1:].strip() for x in diff.splitlines() if x[:1] == "-" and x[:3] != "---"]
    plus = [x[1:].strip() for x in diff.splitlines() if x[:1] == "+" and x[:3] != "+++"]
    return (minus[0] if minus else ""), (plus[0] if plus else "")


def _outcomes(db: Path, module: str) -> dict:
    """Counts per outcome, the survivors and the listed equivalents that were killed."""
    con = sqlite3.connect(db)
    rows = con.execute(
        "SELECT m.start_pos_row, m.operator_name, m.occurrence, r.worker_outcome, r.test_outcome, "
        "r.output, r.diff "
        "FROM mutation_specs m JOIN work_items w ON m.job_id = w.job_id "
        "LEFT JOIN work_results r ON r.job_id = w.job_id"
    ).fetchall()
    con.close()
    counts = {k: 0 for k in ("killed", "survived", "equivalent", "timeout", "incompetent",
                             "pending")}  # fmt: skip
    survivors, equivalent, wrongly_listed = [], [], []
    for line, op, occ, worker, test, output, diff in rows:
        worker, test = str(worker or "").lower(), str(test or "").lower()
        key = (Path(module).name, *_diff_lines(diff or ""))
        where = f"line {line} {op.split('/')[-1]} #{occ}: {key[1]}  ->  {key[2]}"
        if (output or "").strip() == "timeout":  # cosmic-ray counts a timeout as killed
            test = "timeout"
        if "skipped" in worker:
            counts["equivalent"] += (output or "").startswith("equivalent")
            continue
        if not worker:
            counts["pending"] += 1
        elif "abnormal" in worker or test == "timeout":
            counts["timeout"] += 1
        elif "incompetent" in test:
            counts["incompetent"] += 1
        elif "survived" in test and key in EQUIVALENT:
            counts["equivalent"] += 1
            equivalent.append((line, f"{where}  ({EQUIVALENT[key]})"))
        elif "survived" in test:
            counts["survived"] += 1
            survivors.append((line, where))
        else:
            counts["killed"] += 1
            if key in EQUIVALENT:
                wrongly_listed.append((line, where))
    return {"counts": counts, "survivors": [w for _, w in sorted(survivors)],
            "equivalent": [w for _, w in sorted(equivalent)],
            "listed_equivalent_but_killed": [w for _, w in sorted(wrongly_listed)]}


def _done(db: Path) -> int:
    con = sqlite3.connect(db)
    n = con.execute("SELECT COUNT(*) FROM work_results").fetchone()[0]
    con.close()
    return n


def _measure(selected: list[str], env: dict, tree: Path) -> dict:
    """Where a mutant's time goes, unmutated, one process at a time: the interpreter, pytest's
    start-up with the imports and collection of a module's tests, and all its tests (the cost
    of a survivor; a killed mutant stops at its first failing test)."""

    def timed(*cmd: str) -> float:
        t = time.monotonic()
        subprocess.run([sys.executable, *cmd], cwd=tree, env=env, capture_output=True)
        return round(time.monotonic() - t, 2)

    out = {"python_start_s": timed("-c", "pass"),
           "third_party_imports_s": timed("-c", "import pytest, hypothesis, numpy, scipy.signal, "
                                                "numba, pydantic")}  # fmt: skip
    for n in (12, 120):  # the property tests alone (a survivor of most modules runs them)
        env_n = {**env, "HIPEXO_PROPERTY_EXAMPLES": str(n)}
        t = time.monotonic()
        subprocess.run([sys.executable, *PYTEST.split(), P], cwd=tree, env=env_n,
                       capture_output=True)  # fmt: skip
        out[f"property_tests_{n}_examples_s"] = round(time.monotonic() - t, 2)
    for m in selected:
        out[m] = {"pytest_start_and_collect_s": timed(*PYTEST.split(), "--collect-only",
                                                      *MODULES[m]),
                  "all_tests_s": timed(*PYTEST.split(), *MODULES[m])}  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-s", type=float, default=3600.0, help="total time for exec")
    ap.add_argument("--timeout-s", type=float, default=120.0, help="per mutant")
    ap.add_argument("--workers", type=int, default=2, help="mutants tested in parallel")
    ap.add_argument("--only", nargs="*", default=None, help="module file names to run")
    ap.add_argument("--recheck", action="store_true",
                    help="test the survivors and timeouts of earlier runs again (after new tests)")
    ap.add_argument("--timeouts", action="store_true", help="test the timeouts again")
    ap.add_argument("--report", action="store_true", help="only list what the sessions hold")
    ap.add_argument("--examples", type=int, default=12, help="hypothesis examples per property")
    ap.add_argument("--measure", action="store_true",
                    help="only time start-up and the focused tests, unmutated")
    args = ap.parse_args(argv)
    WORK.mkdir(exist_ok=True)
    selected = [m for m in MODULES if not args.only or Path(m).name in args.only]
    if args.report:  # what the sessions hold (the timings belong to runs: see their output)
        report = {}
        for m in selected:
            dbs = sorted(WORK.glob(f"{Path(m).stem}-*.sqlite"))
            if dbs:
                report[m] = {**_outcomes(dbs[-1], m), "timing": {}}
        return _print(report, {})
    t0 = time.monotonic()
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(_tree(0) / "src"),
           "HIPEXO_PROPERTY_EXAMPLES": str(args.examples), "PYTHONDONTWRITEBYTECODE": "1",
           "HIPEXO_PROPERTY_NO_SHRINK": "1"}
    if args.measure:  # in a copy of its own (a mutation run may be using the others)
        tree = _copy_trees(1, "tree-measure")
        out = _measure(selected, {**env, "PYTHONPATH": str(tree / "src")}, tree)
        shutil.rmtree(tree)
        print(json.dumps(out, indent=1))
        (WORK / "measure.json").write_text(json.dumps(out, indent=1))
        return 0
    _copy_trees(args.workers)
    # baseline: every focused test must pass unmutated, else each mutant would count as killed
    files = sorted({a for m in selected for a in MODULES[m] if a.startswith("tests/")})
    tb = time.monotonic()
    base = subprocess.run([sys.executable, *PYTEST.split(), *files], cwd=_tree(0), env=env)
    baseline_s = time.monotonic() - tb
    if base.returncode != 0:
        print("baseline failed: the focused tests do not pass on the unmutated copy")
        return 1
    # a SIGTERM (or Ctrl-C) ends the run cleanly: workers stopped, finished results kept
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    procs, urls = _start_workers(args.workers, env)
    t_end = time.monotonic() + args.budget_s
    report = {}
    try:
        for module in selected:
            config, db = _session(module, args.timeout_s, urls)
            if args.recheck or args.timeouts:
                _forget(db, survivors=args.recheck)
            before, ts = _done(db), time.monotonic()
            left = t_end - time.monotonic()
            if left > 0:
                try:
                    subprocess.run(["cosmic-ray", "exec", str(config), str(db)], cwd=_tree(0),
                                   timeout=left, env=env)  # fmt: skip
                except subprocess.TimeoutExpired:
                    pass  # the budget is spent: what is left stays pending for the next run
            wall, n = time.monotonic() - ts, _done(db) - before
            report[module] = {**_outcomes(db, module), "timing": {
                "tested_this_run": n, "wall_s": round(wall, 1),
                "s_per_mutant": round(wall / n, 2) if n else None,
                "s_per_mutant_per_worker": round(wall * args.workers / n, 2) if n else None}}
    finally:
        _stop(procs)
    run = {"workers": args.workers, "budget_s": args.budget_s, "examples": args.examples,
           "baseline_tests_s": round(baseline_s, 1), "wall_s": round(time.monotonic() - t0, 1),
           "load_average_1min_at_end": round(os.getloadavg()[0], 1)}
    return _print(report, run)


def _print(report: dict, run: dict) -> int:
    keys = ("killed", "survived", "equivalent", "timeout", "incompetent", "pending")
    total = {k: sum(r["counts"][k] for r in report.values()) for k in keys}
    for module, r in report.items():
        c = r["counts"]
        print(f"{module}: " + ", ".join(f"{k} {v}" for k, v in c.items()))
        for w in r["survivors"]:
            print(f"    SURVIVED {w}")
        for w in r["equivalent"]:
            print(f"    equivalent {w}")
        for w in r["listed_equivalent_but_killed"]:
            print(f"    listed as equivalent but KILLED (fix EQUIVALENT): {w}")
    print("total: " + ", ".join(f"{k} {v}" for k, v in total.items()))
    if run:
        print("run: " + ", ".join(f"{k} {v}" for k, v in run.items()))
    print("\n| module | " + " | ".join(keys) + " | s per mutant (per worker) |")
    print("|---" * (len(keys) + 2) + "|")
    for module, r in report.items():
        t = r.get("timing", {})
        per = f"{t['s_per_mutant']} ({t['s_per_mutant_per_worker']})" if t.get("tested_this_run") \
            else "-"  # fmt: skip
        name = module.removeprefix("src/hipexo/")
        print(f"| {name} | " + " | ".join(str(r["counts"][k]) for k in keys) + f" | {per} |")
    print("| total | " + " | ".join(str(total[k]) for k in keys) + " | |")
    (WORK / "report.json").write_text(
        json.dumps({"total": total, "run": run, "modules": report}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
