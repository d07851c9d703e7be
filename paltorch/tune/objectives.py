"""The objectives of a study: what a trial's battles score, each with its direction.

Every objective is read from the last whole epoch of every battle of the trial (its base cases x
``experiment.replications``; ``paltorch.training.CaseSummary``) and comes with a standard error.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from paltorch.config import ConfigError
from paltorch.report.curves import mean_se


@dataclass(frozen=True)
class Objective:
    name: str
    direction: str  # maximize or minimize
    doc: str


OBJECTIVES = {
    o.name: o
    for o in (
        Objective(
            "team_ed", "maximize", "the PAL team's last-epoch team ED (point/turn), mean over the trial's battles"
        ),
        Objective("win_rate", "maximize", "the fraction of the last epoch's rounds the PAL team won"),
        Objective("ed_difference", "maximize", "the PAL team's last-epoch team ED minus the opponent's"),
        Objective("opponent_ed", "minimize", "the opponent's last-epoch team ED"),
        Objective(
            "ed_gap",
            "minimize",
            "mean over the trial's cases of the distance of the case's mean "
            "last-epoch team ED from tune.target [low, high] (0 inside)",
        ),  # fmt: skip
    )
}


def check_objectives(names, target) -> list[Objective]:
    """The objectives named by ``tune.objectives``; ``ConfigError`` for an unknown or repeated one."""
    if isinstance(names, str) or not names:
        raise ConfigError(f"tune.objectives must be a non-empty list of {list(OBJECTIVES)}, got {names!r}")
    out = []
    for name in names:
        if name not in OBJECTIVES:
            raise ConfigError(f"tune.objectives: unknown objective {name!r}; allowed: {list(OBJECTIVES)}")
        if OBJECTIVES[name] in out:
            raise ConfigError(f"tune.objectives repeats {name!r}")
        out.append(OBJECTIVES[name])
    if "ed_gap" in names and (
        len(target) != 2 or not all(isinstance(x, (int, float)) for x in target) or target[0] > target[1]
    ):
        raise ConfigError(f"tune.target must be [low, high] with low <= high (point/turn), got {list(target)!r}")
    return out


def _mean_se(x: np.ndarray) -> tuple[float, float]:
    m, se = mean_se(x)
    return float(m), float(se)


def score(objective: Objective, cases: Sequence, target: Sequence[float]) -> tuple[float, float]:
    """Mean and standard error of ``objective`` over the battles of ``cases`` (``CaseSummary``s)."""
    ed = np.concatenate([np.asarray(c.battle_ed) for c in cases])  # [cases * reps]
    opp = np.concatenate([np.asarray(c.battle_opponent_ed) for c in cases])
    win = np.concatenate([np.asarray(c.battle_win_rate) for c in cases])
    if objective.name == "team_ed":
        return _mean_se(ed)
    if objective.name == "win_rate":
        return _mean_se(win)
    if objective.name == "ed_difference":
        return _mean_se(ed - opp)
    if objective.name == "opponent_ed":
        return _mean_se(opp)
    low, high = target
    gaps, variances = [], []
    for c in cases:  # per case: distance of its mean from [low, high]; s.e. of the mean where outside
        m, se = _mean_se(np.asarray(c.battle_ed))
        gap = max(low - m, 0.0, m - high)
        gaps.append(gap)
        variances.append(se**2 if gap > 0 else 0.0)
    return float(np.mean(gaps)), math.sqrt(sum(variances)) / len(cases)
