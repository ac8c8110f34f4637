"""Figure like the paper's Figure 4: the three tracking metrics for each sweep."""

from __future__ import annotations

from pathlib import Path

from hipexo.tuning.selection import METRICS

LABELS = {
    "within_stride_rmse_nm": "within-stride RMSE (Nm)",
    "between_stride_rmse_nm": "between-stride RMSE (Nm)",
    "oscillation_level": "oscillation level (Nm$^2$ s)",
}
PARAMETER_LABELS = {
    "stiffness": "series spring stiffness (N/m)",
    "kp": "Kp (device units)",
    "ki": "Ki (device units)",
    "kd": "Kd (device units)",
}


def plot_sweeps(sweeps: list[dict], path: Path, simulated: bool = True) -> Path:
    """One row per sweep, one column per metric; the chosen value is marked. Returns `path`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(sweeps), 3, figsize=(11, 2.6 * len(sweeps)), squeeze=False)
    for row, sweep in zip(axes, sweeps, strict=True):
        x = sweep["values"]
        for ax, metric in zip(row, METRICS, strict=True):
            y = sweep[metric]
            ax.plot(x, y, "o-", color="0.25", ms=4)
            best = x.index(sweep["best_value"])
            ax.plot(x[best], y[best], "o", color="tab:red", ms=8, label="chosen")
            ax.set_xlabel(PARAMETER_LABELS[sweep["parameter"]])
            ax.set_ylabel(LABELS[metric])
            if sweep["parameter"] == "stiffness":
                ax.set_xscale("log")
            # Flat sweeps (no effect) must read as flat, not as an offset-scaled slope.
            ax.ticklabel_format(axis="y", useOffset=False)
            lo, hi = min(y), max(y)
            if hi - lo < 0.02 * max(abs(hi), 1e-12):
                ax.set_ylim(lo - 0.05 * abs(hi), hi + 0.05 * abs(hi))
            ax.grid(alpha=0.3)
        row[0].legend(frameon=False, fontsize=8)
    title = "Tuning sweeps"
    if simulated:
        title += " (SIMULATED: hipexo digital twin)"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
