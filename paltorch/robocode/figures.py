"""Figures of the comparisons with real Robocode (``scripts/robocode_learn.py --plot``, ``robocode_eval.py --plot``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

SIDES = (
    ("real", "real Robocode 1.9.3.9 (Java PAL robots)", "tab:red", "-"),
    ("paltorch", "paltorch", "tab:blue", "--"),
)


def _blocks(ed: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``[R, M]`` team EDs -> the block centres, the mean over replications of each block's mean, and
    its standard error over the replications."""
    r, m = ed.shape
    k = m // block
    means = ed[:, : k * block].reshape(r, k, block).mean(-1)  # [R, k]
    se = means.std(0, ddof=1) / np.sqrt(r) if r > 1 else np.zeros(k)
    return (np.arange(k) + 0.5) * block, means.mean(0), se


def learning_curves(result: dict, path: Path, block: int = 10) -> Path:
    """The PAL team's (and its opponent's) learning curves of a ``learn`` result: team ED per ``block``
    rounds, mean ± s.e. over the replications, both systems in one plot."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.5), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for key, label, color, style in SIDES:
        for which, alpha, suffix in (("team_ed", 1.0, "PAL team"), ("opponent_ed", 0.45, "opponent")):
            x, mean, se = _blocks(np.asarray(result[key][which], dtype=float), block)
            ax.errorbar(x, mean, yerr=se, color=color, linestyle=style, alpha=alpha, capsize=2, linewidth=1.2,
                        label=f"{suffix}, {label}")  # fmt: skip
    ax.set_xlabel(f"Round (means of {block}-round blocks)")
    ax.set_ylabel("Team energy derivative (energy/turn)")
    ax.set_title(f"Learning from empty tables: {result['case']}, {result['replications']} replications")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def ed_distributions(result: dict, path: Path) -> Path:
    """The per-round team ED of both systems (an ``evaluate`` result) as two empirical CDFs."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.0), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for key, label, color, style in SIDES:
        for which, alpha, suffix in (("team_ed", 1.0, "PAL team"), ("opponent_ed", 0.45, "opponent")):
            v = np.sort(np.asarray(result[key][which], dtype=float))
            ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", color=color, linestyle=style, alpha=alpha,
                    label=f"{suffix}, {label} (n={v.size})")  # fmt: skip
    ax.set_xlabel("Team energy derivative of a round (energy/turn)")
    ax.set_ylabel("Fraction of rounds")
    ax.set_title(f"Greedy play of the learned tables: {result['case']}, replication {result['replication']}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path
