"""Figures 4-9: mean team-0 ED per epoch vs round, one curve per personality, with SE bars.

Drawn with matplotlib's object API on an Agg canvas, so no pyplot state or backend is touched.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from paltorch.report.paper import FIGURES, PERSONALITIES, STUDY_OPPONENT, FigureSpec

COLORS = {"TS": "tab:red", "TN": "tab:orange", "FS": "tab:green", "FN": "tab:blue"}
MARKERS = {"TS": "v", "TN": "s", "FS": "D", "FN": "o"}


def draw_figures(doc: dict, out_dir: Path) -> dict[str, str | None]:
    """Writes ``figN.png`` for each figure with at least one of its cases; fig key -> file name or None."""
    rows = {row["path"]: row for row in doc["cases"]}
    written = {}
    for spec in FIGURES:
        g = doc["groups"][spec.key]
        if not g["members"]:
            written[spec.key] = None
            continue
        draw_figure(spec, g, rows, out_dir / f"{spec.key}.png")
        written[spec.key] = f"{spec.key}.png"
    return written


def draw_figure(spec: FigureSpec, g: dict, rows: dict[str, dict], path: Path) -> None:
    """One figure from its group (``g`` from analysis.group) and the case rows (by path) holding the curves."""
    fig = Figure(figsize=(7.0, 4.5), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    lo, hi, x_max = np.inf, -np.inf, 0
    for personality in PERSONALITIES:
        member = g["members"].get(personality)
        if member is None:
            continue
        row = rows[member["path"]]
        x, mean, se = (np.asarray(row["curve"][k], dtype=float) for k in ("x", "mean", "se"))
        x_max = max(x_max, row["rounds"])
        if x.size == 0:
            continue
        ax.errorbar(
            x,
            mean,
            yerr=se,
            label=personality,
            color=COLORS[personality],
            marker=MARKERS[personality],
            markersize=4,
            capsize=3,
            linewidth=1.2,
        )
        lo, hi = min(lo, float((mean - se).min())), max(hi, float((mean + se).max()))
    notes = []
    y0, y1 = spec.y_axis
    if np.isfinite(lo) and (lo < y0 or hi > y1):
        pad = 0.05 * (max(hi, y1) - min(lo, y0))
        y0, y1 = min(lo - pad, y0), max(hi + pad, y1)
        notes.append(f"y axis widened from the paper's [{spec.y_axis[0]}, {spec.y_axis[1]}] to fit the data")
    if g["missing"]:
        notes.append("missing: " + ", ".join(f"{m['personality']} (case {m['table6_case']})" for m in g["missing"]))
    ax.set_ylim(y0, y1)
    ax.set_xlim(0, 1.02 * x_max)  # a little room so the last epoch's error bar is not clipped
    ax.set_xlabel("Round")
    ax.set_ylabel("Mean energy derivative (energy/turn)")
    ax.set_title(
        f"Figure {spec.number}. Study {spec.study} ({STUDY_OPPONENT[spec.study]} opponent): {spec.role} personality"
    )
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(title=spec.role, loc="best")
    if notes:
        ax.text(0.01, 0.01, "\n".join(notes), transform=ax.transAxes, fontsize=7, va="bottom", ha="left", color="0.3")
    fig.savefig(path)


def draw_curves(doc: dict, path: Path) -> str:
    """Every case's team-0 learning curve (epoch means, SE bars) in one figure; returns its file name."""
    fig = Figure(figsize=(8.0, 5.0), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for row in doc["cases"]:
        x, mean, se = (np.asarray(row["curve"][k], dtype=float) for k in ("x", "mean", "se"))
        if x.size:
            ax.errorbar(x, mean, yerr=se, label=row["name"], marker="o", markersize=3, capsize=2, linewidth=1.0)
    ax.set_xlabel("Round")
    ax.set_ylabel("Mean energy derivative (energy/turn)")
    ax.set_title("Team-0 ED per epoch, mean and s.e. over replications")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    fig.savefig(path)
    return path.name
