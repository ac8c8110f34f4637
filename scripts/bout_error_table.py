"""The steady-state estimate's error vs bout length, simulated, beside the published table.

    .venv/bin/python scripts/bout_error_table.py [--bouts 400] [--seed 0]

(`hipexo.twin.bout_error`: rest-to-walking transitions through the breath generator, the
fixed-tau exponential fit on the first L minutes; SIMULATED.) Prints a Markdown table.
"""

from __future__ import annotations

import argparse

from hipexo.config.defaults import BOUT_ERROR_TABLE_PCT, SIMULATED_LABEL
from hipexo.twin.bout_error import bout_error_table, bout_errors_pct


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bouts", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    rows = bout_error_table(bout_errors_pct(n_bouts=a.bouts, seed=a.seed))
    print(f"*{SIMULATED_LABEL}; `python scripts/bout_error_table.py --bouts {a.bouts} "
          f"--seed {a.seed}`*\n")
    print("| bout | published MAE | simulated MAE | simulated bias | SD |")
    print("|---|---|---|---|---|")
    for r in rows:
        pub = BOUT_ERROR_TABLE_PCT.get(r["length_min"], float("nan"))
        print(f"| {r['length_min']:g} min | {pub:g} % | {r['mean_abs_error_pct']:.1f} % | "
              f"{r['bias_pct']:+.1f} % | {r['sd_pct']:.1f} % |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
