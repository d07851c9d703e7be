"""The results of a crossplay (``experiment=crossplay``): a round robin of PAL teams, both learning.

Case ``(i, j)`` is team ``i`` as team 0 against team ``j`` as team 1 (``ExperimentSettings.
crossplay_cases``), so every pair plays on both sides. For each pair the matrix pools the battles of
both cases, from team ``i``'s side: the **ED difference** (its last-epoch team ED minus the
opponent's, point/turn) and the **win rate** (the fraction of the last epoch's rounds it won; a draw
is won by neither), mean and standard error over the ``2 * reps`` battles.

The ranking gives each team's mean win rate over all its battles with a 95% t interval, and its
**Bradley-Terry** strength (log scale, geometric mean 0) fitted by Hunter's MM algorithm to the
rounds won between every pair, with half a round added each way per pair so that a team that
never wins has a finite strength; its 95% interval is a percentile bootstrap over battles
(``BOOTSTRAP`` resamples, seeded: the same files give the same numbers).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from paltorch.report.curves import mean_se

MATRIX_FILE = "crossplay.csv"
TABLE_FILE = "crossplay.md"
HEATMAP_FILE = "crossplay.png"
RANKING_FILE = "ranking.csv"
BOOTSTRAP = 1000  # resamples of the Bradley-Terry interval
BT_PRIOR_ROUNDS = 0.5  # rounds added to each side of every pair before the Bradley-Terry fit
BT_ITERATIONS = 10_000  # at most this many MM iterations; it stops once no strength moves by BT_TOLERANCE
BT_TOLERANCE = 1e-12  # log-strength


@dataclass
class PairBattles:
    """The last epoch of every battle of one case (team ``i`` as team 0 against team ``j``), ``[reps]``
    each: both teams' ED and the fraction of rounds each team won; ``rounds``: rounds in the epoch."""

    i: int
    j: int
    ed: np.ndarray
    opponent_ed: np.ndarray
    win_rate: np.ndarray
    opponent_win_rate: np.ndarray
    rounds: int


def _mean_se(x: np.ndarray) -> tuple[float, float]:
    m, se = mean_se(x)
    return float(m), float(se)


def _side(pairs: list[PairBattles], a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """Team ``a``'s ED difference and win rate against ``b`` over the battles of both cases, ``[2 reps]``."""
    ed, win = [], []
    for p in pairs:
        if (p.i, p.j) == (a, b):
            ed.append(p.ed - p.opponent_ed)
            win.append(p.win_rate)
        elif (p.i, p.j) == (b, a):
            ed.append(p.opponent_ed - p.ed)
            win.append(p.opponent_win_rate)
    return np.concatenate(ed), np.concatenate(win)


def bradley_terry(wins: np.ndarray) -> np.ndarray:
    """``[K]`` log-strengths (geometric mean 0) from ``wins [K, K]`` (rounds ``i`` won against ``j``),
    by Hunter's (2004) MM iterations, with ``BT_PRIOR_ROUNDS`` added to every off-diagonal entry."""
    k = wins.shape[0]
    w = wins + BT_PRIOR_ROUNDS * (1 - np.eye(k))  # [K, K]
    games = w + w.T  # [K, K] rounds between i and j
    p = np.ones(k)  # [K]
    for _ in range(BT_ITERATIONS):
        denom = (games / (p[:, None] + p[None, :])).sum(1)  # [K]
        new = w.sum(1) / denom
        new /= math.exp(np.log(new).mean())
        done = np.abs(np.log(new) - np.log(p)).max() < BT_TOLERANCE
        p = new
        if done:
            break
    return np.log(p)


def _wins(pairs: list[PairBattles], k: int, pick: list[np.ndarray] | None = None) -> np.ndarray:
    """``[K, K]`` rounds won by ``i`` against ``j`` (``pick``: the battles of each case to count)."""
    wins = np.zeros((k, k))
    for n, p in enumerate(pairs):
        idx = slice(None) if pick is None else pick[n]
        wins[p.i, p.j] += (p.win_rate[idx] * p.rounds).sum()
        wins[p.j, p.i] += (p.opponent_win_rate[idx] * p.rounds).sum()
    return wins


def crossplay_tables(teams: list[str], pairs: list[PairBattles]) -> tuple[list[dict], list[dict]]:
    """The matrix (one row per ordered pair of different teams) and the ranking (best first)."""
    k = len(teams)
    matrix = []
    for a in range(k):
        for b in range(k):
            if a == b:
                continue
            ed, win = _side(pairs, a, b)
            (em, es), (wm, ws) = _mean_se(ed), _mean_se(win)
            matrix.append({"team": teams[a], "opponent": teams[b], "ed_difference": em, "ed_difference_se": es,
                           "win_rate": wm, "win_rate_se": ws, "battles": len(ed)})  # fmt: skip
    strength = bradley_terry(_wins(pairs, k))
    rng = np.random.default_rng(0)
    boot = np.empty((BOOTSTRAP, k))
    for s in range(BOOTSTRAP):
        pick = [rng.integers(0, len(p.ed), len(p.ed)) for p in pairs]
        boot[s] = bradley_terry(_wins(pairs, k, pick))
    low, high = np.percentile(boot, [2.5, 97.5], axis=0)
    ranking = []
    for a in range(k):
        win = np.concatenate([_side(pairs, a, b)[1] for b in range(k) if b != a])
        m, se = _mean_se(win)
        half = float(stats.t.ppf(0.975, len(win) - 1)) * se if len(win) > 1 else float("nan")
        ranking.append({"team": teams[a], "win_rate": m, "win_rate_low": m - half, "win_rate_high": m + half,
                        "bt_strength": float(strength[a]), "bt_low": float(low[a]), "bt_high": float(high[a]),
                        "battles": len(win)})  # fmt: skip
    ranking.sort(key=lambda r: (-r["bt_strength"], -r["win_rate"], r["team"]))
    for n, row in enumerate(ranking, 1):
        row["rank"] = n
    return matrix, ranking


def _write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, columns)
        w.writeheader()
        for row in rows:
            w.writerow({c: f"{row[c]:.6g}" if isinstance(row[c], float) else row[c] for c in columns})


def _wide(teams: list[str], matrix: list[dict], key: str) -> np.ndarray:
    """``[K, K, 2]`` mean and s.e. of ``key`` (NaN on the diagonal)."""
    k = len(teams)
    out = np.full((k, k, 2), np.nan)
    index = {t: n for n, t in enumerate(teams)}
    for row in matrix:
        out[index[row["team"]], index[row["opponent"]]] = row[key], row[f"{key}_se"]
    return out


def _markdown(teams: list[str], matrix: list[dict], ranking: list[dict]) -> str:
    lines = []
    for key, title, fmt in (("ed_difference", "ED difference (row team minus column team, point/turn)", "{:+.3f}"),
                            ("win_rate", "win rate of the row team", "{:.3f}")):  # fmt: skip
        wide = _wide(teams, matrix, key)
        lines += [f"**{title}**, mean ± s.e.", "", "| team | " + " | ".join(teams) + " |",
                  "|---" * (len(teams) + 1) + "|"]  # fmt: skip
        for a, t in enumerate(teams):
            cells = ["—" if a == b else f"{fmt.format(wide[a, b, 0])} ± {wide[a, b, 1]:.3f}" for b in range(len(teams))]
            lines.append(f"| {t} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += ["**ranking** (Bradley-Terry strength, log scale; win rate over all battles; 95% intervals)", "",
              "| rank | team | strength | win rate |", "|---|---|---|---|"]  # fmt: skip
    for r in ranking:
        lines.append(f"| {r['rank']} | {r['team']} | {r['bt_strength']:+.3f} [{r['bt_low']:+.3f}, {r['bt_high']:+.3f}] "
                     f"| {r['win_rate']:.3f} [{r['win_rate_low']:.3f}, {r['win_rate_high']:.3f}] |")  # fmt: skip
    return "\n".join(lines) + "\n"


def _heatmap(path: Path, teams: list[str], matrix: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k = len(teams)
    fig, axes = plt.subplots(1, 2, figsize=(2.2 + 1.3 * k * 2, 1.6 + 1.0 * k), squeeze=False)
    for ax, (key, title, cmap, center) in zip(
        axes[0],
        (("ed_difference", "ED difference (point/turn)", "RdBu", 0.0), ("win_rate", "win rate", "RdBu", None)),
        strict=True,
    ):
        wide = _wide(teams, matrix, key)
        values = wide[..., 0]
        span = np.nanmax(np.abs(values - (center or 0.0))) or 1.0
        vmin, vmax = (-span, span) if center is not None else (0.0, 1.0)
        im = ax.imshow(values, cmap=cmap, vmin=vmin, vmax=vmax)
        for a in range(k):
            for b in range(k):
                if a != b:
                    ax.text(b, a, f"{values[a, b]:.2f}\n±{wide[a, b, 1]:.2f}", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(k), teams, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(k), teams, fontsize=8)
        ax.set_xlabel("opponent")
        ax.set_ylabel("team")
        ax.set_title(title, fontsize=9)
        fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_crossplay(run_dir: Path, teams: list[str], pairs: list[PairBattles]) -> tuple[list[dict], list[dict]]:
    """Writes ``crossplay.csv``, ``crossplay.md``, ``crossplay.png`` and ``ranking.csv`` in ``run_dir``."""
    matrix, ranking = crossplay_tables(teams, pairs)
    run_dir = Path(run_dir)
    _write_csv(run_dir / MATRIX_FILE, matrix, ["team", "opponent", "ed_difference", "ed_difference_se", "win_rate",
                                               "win_rate_se", "battles"])  # fmt: skip
    _write_csv(run_dir / RANKING_FILE, ranking, ["rank", "team", "bt_strength", "bt_low", "bt_high", "win_rate",
                                                 "win_rate_low", "win_rate_high", "battles"])  # fmt: skip
    (run_dir / TABLE_FILE).write_text(_markdown(teams, matrix, ranking))
    _heatmap(run_dir / HEATMAP_FILE, teams, matrix)
    return matrix, ranking
