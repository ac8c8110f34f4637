"""Figures 5 and 6 on a small synthetic study: readable labels, units, panels, shading.

Each test fails on the old figures: two panels labelled (a), twelve leg-power curves, no phase
shading, contour labels placed by matplotlib on top of the condition markers, and a formula
without units.
"""

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from hipexo.study.figures import CAPTIONS, fig5_metabolic, fig6_biomechanics  # noqa: E402
from hipexo.study.protocol import conditions_table  # noqa: E402

PCT = np.linspace(0, 100, 101)


def _lobe(centre, width, height):
    return height * np.exp(-0.5 * ((PCT - centre) / width) ** 2)


@pytest.fixture(scope="module")
def study():
    conds = conditions_table()
    rows, curves = [], []
    rng = np.random.default_rng(0)
    for p in range(3):
        for _, c in conds.iterrows():
            mag = 0.0 if c.kind != "powered" else c.magnitude_nm_per_kg
            tim = 0.0 if c.kind != "powered" else c.end_timing_pct
            rows.append({"participant": f"P{p}", "condition": c.condition, "kind": c.kind,
                         "end_timing_pct": c.end_timing_pct, "magnitude_nm_per_kg": c.magnitude_nm_per_kg,
                         "metabolic_change_pct": -1.68 * mag * tim + rng.normal(0, 0.5),
                         "hip_bio_moment_mean_nm_per_kg": 0.36 - 0.3 * mag,
                         "preload_w_per_kg": -0.06, "push_off_w_per_kg": 0.3 + mag,
                         "delivered_end_timing_pct": tim, "delivered_magnitude_nm_per_kg": mag})
            power = _lobe(8, 4, -2.5) + _lobe(24, 4, 0.7) + _lobe(38, 4, -0.7) + _lobe(53, 5, 2.6)
            for name, y in (("leg_power_w_per_kg", power), ("hip_bio_moment_nm_per_kg", np.sin(PCT / 16)),
                            ("exo_torque_nm_per_kg", 0 * PCT)):
                curves.append(pd.DataFrame({"participant": f"P{p}", "condition": c.condition, "curve": name,
                                            "stride_pct": PCT, "value": y}))
    model = {"predictors": "desired", "terms": ["Mag:Tim", "(Intercept)"],
             "coefficients": {"Mag:Tim": -1.68, "(Intercept)": 0.0}}
    return pd.DataFrame(rows), pd.concat(curves, ignore_index=True), model


def test_fig6_panels_are_lettered_once_each_and_leg_power_is_readable(study, tmp_path):
    trials, curves, model = study
    fig, _ = fig6_biomechanics(tmp_path, trials, curves, {"hip_moment": model}, True)
    letters = []
    for ax in fig.axes:  # a panel's letter is in its title or, under a model formula, its y label
        m = re.match(r"\((\w)\)", ax.get_title()) or re.match(r"\((\w)\)", ax.get_ylabel())
        letters.append(m.group(1) if m else None)
    assert sorted(x for x in letters if x) == list("abcdef")
    power = next(ax for ax in fig.axes if "leg power" in ax.get_title())
    lines = [ln for ln in power.get_lines() if len(ln.get_xdata()) > 2]
    assert len(lines) == 7  # five high-magnitude conditions, Power-Off, No-Exo
    shaded = {p.get_label() for p in power.patches if not p.get_label().startswith("_")}
    assert shaded == {"collision", "rebound", "preload", "push-off"}
    # the collision span starts at heel strike, where the Power-Off power is negative
    spans = {p.get_label(): p.get_x() for p in power.patches if not p.get_label().startswith("_")}
    assert spans["collision"] == pytest.approx(0.0) and spans["push-off"] > 40
    plt.close(fig)


def test_fig5_contour_labels_keep_off_the_markers_and_the_formula_has_units(study, tmp_path):
    trials, _, model = study
    fig, _ = fig5_metabolic(tmp_path, trials, model, True)
    ax = fig.axes[0]
    fig.canvas.draw()
    assert "Mag in Nm/kg" in ax.get_title() and "Tim in % stride" in ax.get_title()
    marks = ax.transData.transform(ax.collections[-1].get_offsets())  # the condition markers
    labels = [t for t in ax.texts if t.get_text().endswith("%")]
    assert len(labels) >= 4
    radius_px = np.sqrt(160) / 2 * fig.dpi / 72  # scatter s=160 pt^2
    for t in labels:
        box = t.get_window_extent()
        centre = np.array([(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2])
        half = np.array([box.width / 2, box.height / 2])
        # distance from each marker centre to the label's box, minus the marker radius
        gap = np.linalg.norm(np.clip(np.abs(marks - centre) - half, 0, None), axis=1) - radius_px
        assert gap.min() > 2, f"label {t.get_text()} touches a marker"
    plt.close(fig)


def test_every_figure_has_a_caption():
    assert set(CAPTIONS) == {"fig3_profiles", "fig5_metabolic", "fig6_biomechanics"}
    assert "Nm/kg" in CAPTIONS["fig5_metabolic"] and "% stride" in CAPTIONS["fig5_metabolic"]
