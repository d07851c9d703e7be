"""Compares the decisive-turn distributions and win splits of two round files (battle.py JSON).

    python scripts/compare_rounds.py docs/validation/robocode_myfirstteam.json docs/validation/paltorch_myfirstteam.json

For each file: rounds, mean, median, p10, p90 of the decided turn (with bootstrap standard
errors, 2,000 resamples, fixed seed) and the a / b / draw split; then the differences in units of
their combined standard error and a two-sample Kolmogorov-Smirnov test (asymptotic p-value).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

STATS = ("mean", "median", "p10", "p90")


def load(path: str) -> tuple[np.ndarray, dict[str, int]]:
    try:
        rows = json.loads(Path(path).read_text())["rounds"]
        turns = np.array([r["decided_turn"] for r in rows], dtype=np.float64)
        wins = {w: sum(r["winner"] == w for r in rows) for w in ("a", "b", "draw")}
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise ValueError(f"{path}: not a rounds file ({err})") from None
    if len(turns) < 2:
        raise ValueError(f"{path}: needs at least 2 rounds")
    return turns, wins


def stats(x: np.ndarray) -> dict[str, float]:
    return {"mean": x.mean(), "median": np.median(x), "p10": np.percentile(x, 10), "p90": np.percentile(x, 90)}


def bootstrap_se(x: np.ndarray, resamples: int = 2000, seed: int = 0) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    draws = [stats(rng.choice(x, size=len(x))) for _ in range(resamples)]
    return {k: float(np.std([d[k] for d in draws], ddof=1)) for k in STATS}


def ks_test(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Two-sample Kolmogorov-Smirnov statistic and its asymptotic p-value."""
    grid = np.sort(np.concatenate([x, y]))
    fx = np.searchsorted(np.sort(x), grid, side="right") / len(x)
    fy = np.searchsorted(np.sort(y), grid, side="right") / len(y)
    d = float(np.abs(fx - fy).max())
    n = len(x) * len(y) / (len(x) + len(y))
    lam = (math.sqrt(n) + 0.12 + 0.11 / math.sqrt(n)) * d
    p = 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 101))
    return d, min(max(p, 0.0), 1.0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("first")
    p.add_argument("second")
    args = p.parse_args(argv)
    try:
        (x, wx), (y, wy) = load(args.first), load(args.second)
    except ValueError as err:
        print(f"compare_rounds.py: {err}", file=sys.stderr)
        return 2
    sx, sy, ex, ey = stats(x), stats(y), bootstrap_se(x), bootstrap_se(y)
    print(f"{'':10s}{Path(args.first).name:>32s}{Path(args.second).name:>32s}{'diff / SE':>12s}")
    print(f"{'rounds':10s}{len(x):>32d}{len(y):>32d}")
    for k in STATS:
        z = (sy[k] - sx[k]) / math.hypot(ex[k], ey[k])
        print(f"{k:10s}{sx[k]:>22.1f} +- {ex[k]:6.1f}{sy[k]:>22.1f} +- {ey[k]:6.1f}{z:>12.2f}")
    fa, fb = wx["a"] / len(x), wy["a"] / len(y)
    se = math.sqrt(fa * (1 - fa) / len(x) + fb * (1 - fb) / len(y))
    split = lambda w: f"{w['a']} / {w['b']} / {w['draw']}"  # noqa: E731
    print(f"{'a/b/draw':10s}{split(wx):>32s}{split(wy):>32s}{(fb - fa) / se:>12.2f}")
    d, pval = ks_test(x, y)
    print(f"Kolmogorov-Smirnov: D = {d:.3f}, p = {pval:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
