"""``paltorch.report.crossplay``: the Bradley-Terry fit, the matrix's symmetry, the ranking's intervals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from paltorch.report.crossplay import BT_PRIOR_ROUNDS, PairBattles, bradley_terry, crossplay_tables


def test_bradley_terry_of_two_teams_is_the_log_odds_of_their_rounds():
    s = bradley_terry(np.array([[0.0, 30.0], [10.0, 0.0]]))
    assert s[0] - s[1] == pytest.approx(math.log((30 + BT_PRIOR_ROUNDS) / (10 + BT_PRIOR_ROUNDS)), abs=1e-12)
    assert s.sum() == pytest.approx(0.0, abs=1e-12)  # geometric mean 1


def test_bradley_terry_recovers_the_strengths_that_made_the_wins():
    p = np.array([4.0, 2.0, 1.0])
    games = 1e6
    wins = np.array([[0 if i == j else games * p[i] / (p[i] + p[j]) for j in range(3)] for i in range(3)])
    s = bradley_terry(wins)
    assert np.allclose(s - s.mean(), np.log(p) - np.log(p).mean(), atol=1e-5)


def pairs(k: int, reps: int, seed: int = 0) -> list[PairBattles]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        for j in range(k):
            if i != j:
                win = rng.uniform(0, 0.5, reps)
                out.append(PairBattles(i, j, rng.normal(-0.2, 0.05, reps), rng.normal(-0.2, 0.05, reps), win,
                                       0.5 - win, 10))  # fmt: skip
    return out


def test_the_matrix_pools_both_sides_of_each_pair():
    teams = ["A", "B", "C"]
    matrix, ranking = crossplay_tables(teams, pairs(3, 4))
    by = {(r["team"], r["opponent"]): r for r in matrix}
    assert len(matrix) == 6 and all(r["battles"] == 8 for r in matrix)
    for a in teams:
        for b in teams:
            if a != b:
                assert by[a, b]["ed_difference"] == pytest.approx(-by[b, a]["ed_difference"], abs=1e-15)
                assert by[a, b]["ed_difference_se"] == pytest.approx(by[b, a]["ed_difference_se"], abs=1e-15)
    assert [r["rank"] for r in ranking] == [1, 2, 3]
    for r in ranking:
        assert r["bt_low"] <= r["bt_strength"] <= r["bt_high"]
        assert r["win_rate_low"] <= r["win_rate"] <= r["win_rate_high"] and r["battles"] == 16
    assert crossplay_tables(teams, pairs(3, 4)) == (matrix, ranking)  # seeded bootstrap: the same numbers
