"""Mutation testing of the control law and the tracking metrics (`make mutants`).

Runs cosmic-ray, one session per module with a focused test selection, in a copy of the
repository (`.mutants/tree`: the mutated files are written to disk, never in the checkout),
within a total time budget; prints killed / survived / timeout per module and every survivor.
Sessions are kept in `.mutants/`; a second run continues what the budget left pending (a
module whose source changed starts a new session).

The mutated code runs interpreted (NUMBA_DISABLE_JIT=1): compiling the controller tick anew for
each of hundreds of mutants would take hours, and njit code has Python semantics here (the
only difference, integer and float division by zero, never occurs in these modules: each
division is by a validated positive parameter or guarded). `make test` runs the same tests
compiled. The property tests run with fewer examples (HIPEXO_PROPERTY_EXAMPLES).

Not mutated: control/state.py (array layout constants: a mutant aliases two slots, which the
layout's own use exposes or leaves equivalent) and control/jit_cache.py (covered by
tests/control/test_jit_cache.py, whose subprocesses must compile for real).

    python tools/mutants.py [--budget-s 1200] [--timeout-s 120] [--only safety.py ...]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / ".mutants"
TREE = WORK / "tree"

P = "tests/control/test_safety_properties.py"
B = "tests/control/test_boundaries.py"
#: module -> focused tests (pytest arguments), fastest first so that -x stops early
MODULES = {  # in order of priority: what a budget leaves pending comes last
    "src/hipexo/control/safety.py": [B, "tests/control/test_safety.py", P,
                                     "-k", "not storm and not window"],
    "src/hipexo/control/phase.py": [B, "tests/control/test_phase.py", "tests/control/test_safety.py",
                                    P, "-k", "not window"],
    "src/hipexo/control/pid.py": [B, "tests/control/test_pid.py", "tests/control/test_controller.py",
                                  P, "-k", "not storm and not window"],
    "src/hipexo/control/force.py": ["tests/control/test_force.py", "tests/control/test_safety.py"],
    "src/hipexo/control/controller.py": [B, "tests/control/test_safety.py",
                                         "tests/control/test_controller.py",
                                         "tests/control/test_phase.py", P],
    "src/hipexo/control/profile.py": [B, "tests/control/test_profile.py",
                                      "tests/control/test_controller.py", P, "-k",
                                      "window or not properties"],
    "src/hipexo/control/config.py": ["tests/control/test_controller.py",
                                     "tests/control/test_profile.py", "tests/control/test_safety.py",
                                     "tests/control/test_phase.py", "tests/control/test_pid.py"],
    "src/hipexo/analysis/tracking.py": ["tests/analysis/test_tracking.py"],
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


def _copy_tree() -> None:
    """Fresh copy of the tracked sources and tests (what a mutant may touch is only here)."""
    if TREE.exists():
        shutil.rmtree(TREE)
    for part in ("src", "tests", "docs", "pyproject.toml"):
        src = ROOT / part
        if src.is_dir():
            shutil.copytree(src, TREE / part, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, TREE / part)


def _session(module: str, timeout_s: float) -> tuple[Path, Path]:
    name = Path(module).stem
    digest = hashlib.sha256((ROOT / module).read_bytes()).hexdigest()[:12]
    tests = " ".join(MODULES[module])
    cmd = f"{sys.executable} -m pytest -x -q -n 0 -p no:cacheprovider {tests}"
    config = WORK / f"{name}.toml"
    db = WORK / f"{name}-{digest}.sqlite"
    config.write_text(
        "[cosmic-ray]\n"
        f'module-path = "{module}"\n'
        f"timeout = {timeout_s}\n"
        "excluded-modules = []\n"
        f"test-command = {json.dumps(cmd)}\n"
        '[cosmic-ray.distributor]\nname = "local"\n' + FILTERS
    )
    if not db.exists():
        for old in WORK.glob(f"{name}-*.sqlite"):
            old.unlink()
        subprocess.run(["cosmic-ray", "init", str(config), str(db)], cwd=TREE, check=True)
        subprocess.run(["cr-filter-operators", str(db), str(config)], cwd=TREE, check=True)
        # `# pragma: no mutate` marks a line whose mutants are argued equivalent beside it
        subprocess.run(["cr-filter-pragma", str(db)], cwd=TREE, check=True)
        _skip_decorators(db, TREE / module)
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


def _forget_survivors(db: Path) -> None:
    con = sqlite3.connect(db)
    con.execute("DELETE FROM work_results WHERE test_outcome = 'SURVIVED'")
    con.commit()
    con.close()


def _outcomes(db: Path) -> dict:
    """Counts per outcome and the survivors' (line, operator, occurrence)."""
    con = sqlite3.connect(db)
    rows = con.execute(
        "SELECT m.start_pos_row, m.operator_name, m.occurrence, r.worker_outcome, r.test_outcome, "
        "r.output "
        "FROM mutation_specs m JOIN work_items w ON m.job_id = w.job_id "
        "LEFT JOIN work_results r ON r.job_id = w.job_id"
    ).fetchall()
    con.close()
    counts = {"killed": 0, "survived": 0, "timeout": 0, "incompetent": 0, "pending": 0,
              "equivalent": 0}
    survivors = []
    for line, op, occ, worker, test, output in rows:
        worker, test = str(worker or "").lower(), str(test or "").lower()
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
        elif "survived" in test:
            counts["survived"] += 1
            survivors.append((line, op.split("/")[-1], occ))
        else:
            counts["killed"] += 1
    return {"counts": counts, "survivors": sorted(survivors)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-s", type=float, default=1200.0, help="total time for exec")
    ap.add_argument("--timeout-s", type=float, default=120.0, help="per mutant")
    ap.add_argument("--only", nargs="*", default=None, help="module file names to run")
    ap.add_argument("--recheck", action="store_true",
                    help="test the survivors of earlier runs again (after adding tests)")
    ap.add_argument("--report", action="store_true", help="only list what the sessions hold")
    ap.add_argument("--examples", type=int, default=12, help="hypothesis examples per property")
    args = ap.parse_args(argv)
    WORK.mkdir(exist_ok=True)
    selected = [m for m in MODULES if not args.only or Path(m).name in args.only]
    if args.report:
        dbs = {m: sorted(WORK.glob(f"{Path(m).stem}-*.sqlite")) for m in selected}
        return _print({m: _outcomes(d[-1]) for m, d in dbs.items() if d})
    _copy_tree()
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(TREE / "src"),
           "HIPEXO_PROPERTY_EXAMPLES": str(args.examples)}  # fmt: skip
    os.environ.update(env)
    # baseline: every focused test must pass unmutated, else each mutant would count as killed
    files = sorted({a for m in selected for a in MODULES[m] if a.startswith("tests/")})
    base = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-n", "0", "-p",
                           "no:cacheprovider", *files], cwd=TREE, env=env)  # fmt: skip
    if base.returncode != 0:
        print("baseline failed: the focused tests do not pass on the unmutated copy")
        return 1
    t_end = time.monotonic() + args.budget_s
    report = {}
    for module in selected:
        _, db = _session(module, args.timeout_s)
        if args.recheck:
            _forget_survivors(db)
        left = t_end - time.monotonic()
        if left > 0:
            try:
                subprocess.run(["cosmic-ray", "exec", str(WORK / f"{Path(module).stem}.toml"),
                                str(db)], cwd=TREE, timeout=left, env=env)  # fmt: skip
            except subprocess.TimeoutExpired:
                pass  # the budget is spent: what is left stays pending for the next run
        report[module] = _outcomes(db)
    return _print(report)


def _print(report: dict) -> int:
    total = {k: sum(r["counts"][k] for r in report.values()) for k in
             ("killed", "survived", "timeout", "incompetent", "pending", "equivalent")}  # fmt: skip
    for module, r in report.items():
        c = r["counts"]
        print(f"{module}: " + ", ".join(f"{k} {v}" for k, v in c.items()))
        for line, op, occ in r["survivors"]:
            print(f"    survived: line {line} {op} #{occ}")
    print("total: " + ", ".join(f"{k} {v}" for k, v in total.items()))
    (WORK / "report.json").write_text(json.dumps({"total": total, "modules": report}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
