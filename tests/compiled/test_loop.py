"""The fused loop (``paltorch.compiled.loop``) against the TorchRL loop it implements: the same
Q-tables, round records and policy counters, bit for bit."""

from __future__ import annotations

import numba
import pytest
import torch

from paltorch.learning import build
from paltorch.loops.fused_loop import FusedLoop
from paltorch.metrics.rounds import RoundRecorder
from paltorch.pal.personality import ROLES

# All 12 role x {TS, FN} cases against both opponents, one battle each, in one batch.
CASES = [(opponent, role, name) for opponent in ("static", "learning") for role in ROLES for name in ("TS", "FN")]
TURNS = 1500


def _objects(cases, rounds: int, max_round_turns: int | None = None, seed: int = 5, adjustment: str = "scale"):
    b = len(cases)
    personality = {role: [name if r == role else "none" for _, r, name in cases] for role in ROLES}
    env, policy, learner = build(
        b, [o for o, _, _ in cases], personality, seed=seed, backend="numba", max_round_turns=max_round_turns,
        alpha=0.2, gamma=0.8, epsilon=0.3, reward_adjustment=adjustment,
    )  # fmt: skip
    return env, policy, learner, RoundRecorder(b, rounds, 2, 5, torch.float64, "cpu")


def torchrl_loop(objects, turns: int | None = None):
    """The loop of ``training.run`` with ``training.loop=torchrl``, for ``turns`` steps or until every
    battle played its rounds."""
    env, policy, learner, rec = objects
    td = env.reset()
    active, steps = rec.active, 0
    with torch.no_grad():
        while bool(active.any()) and (turns is None or steps < turns):
            policy(td)
            rec.count_choices(td)
            out, td = env.step_and_maybe_reset(td)
            learner.update(out, active)
            steps += 1
            if bool(rec.end_rounds(out.get("next")).any()):
                active = rec.active
    return objects


def fused_loop(objects, chunks):
    """The fused loop in calls of ``chunks`` turns each (an int repeats until every battle finished)."""
    env, policy, learner, rec = objects
    env.reset()
    loop = FusedLoop(env, policy, learner, rec)
    if isinstance(chunks, int):
        while bool(rec.active.any()):
            loop.play(chunks)
    else:
        for k in chunks:
            loop.play(k)
    return objects


def assert_same_learning(a, b, calls: bool = True) -> None:
    _, pa, la, ra = a
    _, pb, lb, rb = b
    for role in ROLES:
        assert torch.equal(la.tables.tables[role], lb.tables.tables[role]), role
        assert torch.equal(ra.actions[role], rb.actions[role]), role
    for key in ("done_rounds", "team_ed", "robot_ed", "decided_turn", "winner"):
        assert torch.equal(getattr(ra, key), getattr(rb, key)), key
    for key in ra.counts:
        assert torch.equal(ra.counts[key], rb.counts[key]), key
    if calls:
        assert torch.equal(pa.calls, pb.calls)


@pytest.fixture(scope="module")
def mixed_torchrl():
    return torchrl_loop(_objects(CASES, rounds=10), turns=TURNS)


def test_mixed_batch_of_all_cases_over_1500_turns(mixed_torchrl):
    fused = fused_loop(_objects(CASES, rounds=10), [TURNS])
    assert_same_learning(mixed_torchrl, fused)
    rec = fused[3]
    assert int(rec.done_rounds.sum()) >= len(CASES)  # rounds ended (and were recorded) on the way
    assert float(fused[2].tables.tables["commander"].detach().abs().sum()) > 0  # and the agents learned


def test_the_call_size_does_not_change_the_numbers(mixed_torchrl):
    fused = fused_loop(_objects(CASES, rounds=10), [1, 2, 3, 50, 444, 500, TURNS - 1000])
    assert_same_learning(mixed_torchrl, fused)


def test_the_thread_count_does_not_change_the_numbers(mixed_torchrl):
    threads = numba.get_num_threads()
    try:
        for count in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
            numba.set_num_threads(count)
            assert_same_learning(mixed_torchrl, fused_loop(_objects(CASES, rounds=10), [TURNS]))
    finally:
        numba.set_num_threads(threads)


def test_battles_stop_after_their_last_round():
    """Until every battle has played its rounds (truncated ones included): the same records; a
    finished battle is not stepped any more (the TorchRL loop steps it without learning)."""
    cases = CASES[::3]
    a = torchrl_loop(_objects(cases, rounds=3, max_round_turns=70, seed=9))
    b = fused_loop(_objects(cases, rounds=3, max_round_turns=70, seed=9), 64)
    assert_same_learning(a, b, calls=False)
    assert bool((b[3].done_rounds == 3).all())
    assert bool((b[1].calls <= a[1].calls).all())
    assert int(FusedLoop(*b).play(100)) == 0  # nothing left to play


@pytest.mark.parametrize("adjustment", ["gains", "bonus"])
def test_both_loops_give_the_same_numbers_with_each_reward_adjustment(adjustment):
    """``learner.reward_adjustment``'s variants of Eq. 3 (another factor for negative base rewards):
    bit-identical in both loops, and not the paper's numbers."""
    cases = CASES[::2]
    a = torchrl_loop(_objects(cases, rounds=3, max_round_turns=150, seed=3, adjustment=adjustment))
    b = fused_loop(_objects(cases, rounds=3, max_round_turns=150, seed=3, adjustment=adjustment), 100)
    assert_same_learning(a, b, calls=False)
    paper = fused_loop(_objects(cases, rounds=3, max_round_turns=150, seed=3), 100)
    for role in ROLES:
        assert not torch.equal(paper[2].tables.tables[role], b[2].tables.tables[role]), role


def test_the_fused_loop_needs_the_numba_engine():
    env, policy, learner = build(2, backend="torch")
    env.reset()
    with pytest.raises(ValueError, match="needs a reset BattleEnv"):
        FusedLoop(env, policy, learner, RoundRecorder(2, 3, 2, 5, torch.float64, "cpu"))


def test_learn_gives_the_same_curves_with_both_loops():
    from paltorch.learning import learn

    curves = {}
    for loop in ("torchrl", "fused"):
        env, policy, learner = build(3, ["static", "learning", "static"], {"gunner": "TN"}, seed=4, max_round_turns=90)
        curves[loop] = learn(env, policy, learner, rounds=2, loop=loop)
    a, b = curves["torchrl"], curves["fused"]
    assert torch.equal(a.team_ed, b.team_ed) and torch.equal(a.decided_turn, b.decided_turn)
    assert torch.equal(a.winner, b.winner) and a.turns >= b.turns > 0
