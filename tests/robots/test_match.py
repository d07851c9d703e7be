"""``Match`` and ``play``: numba against torch from the same seed, and the compiled match kernel
(many turns per call) against the one-turn-per-call path, bit for bit.

numba against torch: the engines are not bit for bit over a rollout (docs/fidelity.md, "Differences
from Robocode"): they agree to 1e-9 per turn from the same state except on turns whose outcome
depends on the order in which robots and bullets are processed, and a rounding difference of a few
ulp (torch's ``atan2`` / ``hypot`` against Java's fdlibm) can flip a later decision of a program.
So two matches of one seed drift apart within tens of turns, and their ``MatchResult`` (decided
turns, winners, totals) differ; what is tested is that they start alike and that every battle's
first difference beyond 1e-9 follows one of those two causes. (The per-round distributions agree
within sampling error: docs/fidelity.md, ``scripts/compare_rounds.py``.)
"""

from __future__ import annotations

import math
from dataclasses import fields

import numba
import pytest
import torch

from paltorch.arena import ArenaState
from paltorch.compiled.threads import set_threads
from paltorch.robots import match as match_module
from paltorch.robots.match import Match, play, play_turn_by_turn
from tests.compiled.arena.test_step import TOLERANCE, _order_sensitive

PAIRINGS = [("sample_team", "sample_team"), ("random", "sample_team")]


def _worst(a, b) -> torch.Tensor:
    """``[B]`` the largest difference over every field of two states / event sets (inf: a non-float
    field differs; NaN equals NaN)."""
    worst = torch.zeros(a.x.shape[0] if isinstance(a, ArenaState) else a.fired.shape[0], dtype=torch.float64)
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x[0].numel() == 0:
            continue
        if x.is_floating_point():
            same = (x == y) | (torch.isnan(x) & torch.isnan(y))
            d = torch.where(same, 0.0, torch.nan_to_num((x - y).abs(), nan=math.inf)).to(torch.float64)
        else:
            d = torch.where(x != y, math.inf, 0.0)
        worst = torch.maximum(worst, d.reshape(d.shape[0], -1).amax(1))
    return worst


@pytest.mark.slow
@pytest.mark.parametrize(("team_a", "team_b"), PAIRINGS)
def test_numba_and_torch_matches_agree_until_a_documented_cause_of_drift(team_a, team_b):
    """6 battles, 60 turns from one seed: the same start bit for bit; then, per battle, every turn
    to 1e-9 until a turn that is order-sensitive or follows a sub-1e-9 difference."""
    b, turns = 6, 60
    torch_match = Match(team_a, team_b, b, seed=3, backend="torch")
    numba_match = Match(team_a, team_b, b, seed=3, backend="numba")
    assert torch.equal(_worst(torch_match.state, numba_match.state), torch.zeros(b))
    drifted = [None] * b  # the turn of the first difference beyond 1e-9
    agreed = 0  # battle-turns that agreed to 1e-9
    for turn in range(1, turns + 1):
        before = torch_match.state
        ulp = _worst(before, numba_match.state)  # sub-tolerance differences left by earlier turns
        events_t, events_n = torch_match.step(), numba_match.step()
        assert not bool(torch_match.state.round_done.any())  # no round ends this early (seed 3)
        worst = torch.maximum(_worst(torch_match.state, numba_match.state), _worst(events_t, events_n))
        for i in range(b):
            if drifted[i] is not None:
                continue
            if float(worst[i]) <= TOLERANCE:
                agreed += 1
                continue
            why = _order_sensitive(before, torch_match.state, events_t, i)
            assert why is not None or float(ulp[i]) > 0, f"battle {i} differs at turn {turn} with no cause"
            drifted[i] = turn
    assert agreed >= b * 20, drifted  # every battle agrees for tens of turns on average


@pytest.mark.parametrize(("team_a", "team_b"), PAIRINGS)
def test_the_match_kernel_equals_the_turn_by_turn_path(team_a, team_b):
    """``play`` on numba (the compiled match kernel) == one ``Match.step`` per turn: every round's
    decided turn and winner, every total and the battle-turns, bit for bit (6 battles x 3 rounds)."""
    kernel = play(team_a, team_b, rounds=3, battles=6, seed=2, backend="numba")
    turn_by_turn = play_turn_by_turn(Match(team_a, team_b, 6, seed=2, backend="numba"), 3)
    assert kernel == turn_by_turn
    assert len(kernel.rounds) == 18 and kernel.shots[0] > 0 and kernel.hits[1] > 0 and kernel.bullet_damage[0] > 0


def test_the_turns_per_call_and_the_thread_count_change_no_number(monkeypatch):
    """``play`` with 7 turns per kernel call on 1 thread == the default call size on 2 threads."""
    reference = play("random", "sample_team", rounds=2, battles=5, seed=4, backend="numba")
    threads = numba.get_num_threads()
    monkeypatch.setattr(match_module, "_TURNS_PER_CALL", 7)
    try:
        set_threads(1)
        assert play("random", "sample_team", rounds=2, battles=5, seed=4, backend="numba") == reference
    finally:
        set_threads(threads)


def test_advance_equals_steps_and_restarts():
    """``Match.advance`` on numba (one kernel call) leaves the arena where ``advance`` on the per-turn
    path (``step`` and ``restart``) does, and counts the same rounds (rounds end within 1,500 turns)."""
    kernel = Match("random", "sample_team", 4, seed=6, backend="numba")
    stepped = Match("random", "sample_team", 4, seed=6, backend="numba")

    ended_kernel = kernel.advance(700) + kernel.advance(800)
    ended = 0
    for _ in range(1500):
        stepped.step()
        over = stepped.state.round_done
        if bool(over.any()):
            stepped.restart(over)
            ended += int(over.sum())
    assert ended_kernel == ended > 0
    assert torch.equal(_worst(kernel.state, stepped.state), torch.zeros(4))
    with pytest.raises(ValueError, match="turns must be an integer >= 1, got 0"):
        kernel.advance(0)
