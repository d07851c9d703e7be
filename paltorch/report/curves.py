"""Learning curves and per-case summaries: epoch means over rounds, then mean and SE over replications.

An epoch is ``epoch_rounds`` consecutive rounds; only whole epochs count (``rounds // epoch_rounds``,
the rest dropped). P = replications, E = epochs.
"""

from __future__ import annotations

import math

import numpy as np

from paltorch.report.load import Case


def epoch_means(values: np.ndarray, epoch_rounds: int) -> np.ndarray:
    """``[P, Q] -> [P, E]`` mean of each whole epoch, per replication."""
    p, q = values.shape
    e = q // epoch_rounds
    return values[:, : e * epoch_rounds].reshape(p, e, epoch_rounds).mean(-1)


def mean_se(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Over replications (axis 0): the mean and ``std(ddof=1) / sqrt(n)`` (0 when n = 1)."""
    n = values.shape[0]
    se = values.std(0, ddof=1) / math.sqrt(n) if n > 1 else np.zeros_like(values[0])
    return values.mean(0), se


def case_epochs(case: Case, team: int = 0) -> np.ndarray:
    """``[P, E]`` epoch-mean ED of ``team`` (0 = PAL team, 1 = opponent)."""
    return epoch_means(case.team_ed[..., team], case.epoch_rounds)


def learning_curve(case: Case) -> dict:
    """Team-0 curve: ``x`` [E] the round at each epoch's end, ``mean`` and ``se`` [E] over replications."""
    ep = case_epochs(case)
    mean, se = mean_se(ep)
    x = case.epoch_rounds * np.arange(1, ep.shape[1] + 1)
    return {"x": x, "mean": mean, "se": se}


def case_summary(case: Case) -> dict:
    """The case-table numbers: last-epoch ED of both teams (mean, SE), last-epoch win rate, mean round length."""
    row = {"epochs": case.rounds // case.epoch_rounds, "mean_round_length": float(case.decided_turn.mean())}
    if row["epochs"] == 0:
        return row | {
            "team_ed_last": None,
            "team_ed_last_se": None,
            "opponent_ed_last": None,
            "opponent_ed_last_se": None,
            "win_rate_last": None,
        }
    for team, key in ((0, "team_ed_last"), (1, "opponent_ed_last")):
        mean, se = mean_se(case_epochs(case, team)[:, -1])
        row[key], row[f"{key}_se"] = float(mean), float(se)
    e, k = row["epochs"], case.epoch_rounds
    row["win_rate_last"] = float((case.winner[:, (e - 1) * k : e * k] == 1).mean())
    return row


def action_shares(case: Case, role: str) -> list[float] | None:
    """``[A]`` share of each of ``role``'s actions among team 0's choices in the last whole epoch, pooled
    over replications and robots; None without the role's counts, a whole epoch or any choice."""
    counts = case.actions.get(role)
    e, k = case.rounds // case.epoch_rounds, case.epoch_rounds
    if counts is None or e == 0:
        return None
    total = counts[:, (e - 1) * k : e * k, 0].sum((0, 1)).astype(np.float64)  # [A]
    return (total / total.sum()).tolist() if total.sum() > 0 else None
