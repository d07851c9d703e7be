"""RoundRecorder on hand-made rounds: the rows, the action counts and inactive battles."""

from __future__ import annotations

import torch
from tensordict import TensorDict

from paltorch.metrics.rounds import RoundRecorder
from paltorch.pal.personality import ROLES

B, T, R = 2, 2, 2
N = T * R


def step_td(actions: dict[str, list], masks: dict[str, list]) -> TensorDict:
    groups = {
        role: TensorDict(
            {"action": torch.tensor(actions[role]).view(B, T, R), "mask": torch.tensor(masks[role]).view(B, T, R)},
            batch_size=(B, T, R),
        )
        for role in ROLES
    }
    return TensorDict(groups, batch_size=(B,))


def next_td(done: list[bool], final: list, start: list, fought: list, turn: list[int], winner: list[int], shots: list):
    shape = (B, T, R)
    robots = TensorDict(
        {
            "energy_final": torch.tensor(final, dtype=torch.float64).view(shape),
            "energy_start": torch.tensor(start, dtype=torch.float64).view(shape),
            "turns_fought": torch.tensor(fought).view(shape),
            "shots": torch.tensor(shots).view(shape),
            "hits": torch.zeros(shape, dtype=torch.int64),
            "teammate_hits": torch.zeros(shape, dtype=torch.int64),
        },
        batch_size=shape,
    )
    return TensorDict(
        {
            "done": torch.tensor(done).view(B, 1),
            "robots": robots,
            "turn": torch.tensor(turn).view(B, 1),
            "winner": torch.tensor(winner).view(B, 1),
        },
        batch_size=(B,),
    )


def test_rows_of_hand_made_rounds():
    rec = RoundRecorder(B, rounds=2, teams=T, robots_per_team=R, dtype=torch.float64, device="cpu")
    every = {role: [True] * (B * N) for role in ROLES}
    # turn 1: everyone chooses action 1 (commander), 0 (driver), 3 (gunner); battle 1's team 1 does not choose
    acts = {"commander": [1] * 8, "driver": [0] * 8, "gunner": [3] * 8}
    masks = {role: [True] * 6 + [False] * 2 for role in ROLES}
    rec.count_choices(step_td(acts, masks))
    final = [40.0, 0.0, 100.0, 100.0] * 2
    start = [100.0, 100.0, 100.0, 100.0] * 2
    fought = [300, 50, 300, 300] * 2
    # battle 0's round ends (team 1 won at turn 300); battle 1 goes on
    done = rec.end_rounds(next_td([True, False], final, start, fought, [300, 9], [2, 0], [3, 1, 0, 2] * 2))
    assert done.tolist() == [True, False] and rec.done_rounds.tolist() == [1, 0]
    assert rec.team_ed[0, 0].tolist() == [(-0.2 - 2.0) / 2, 0.0]
    assert rec.robot_ed[0, 0].tolist() == [-0.2, -2.0, 0.0, 0.0]
    assert rec.decided_turn[0, 0] == 300 and rec.winner[0, 0] == 2
    assert rec.counts["shots"][0, 0].tolist() == [3, 1, 0, 2]
    assert rec.actions["commander"][0, 0].tolist() == [[0, 2, 0, 0], [0, 2, 0, 0]]
    assert rec.actions["gunner"][0, 0, 0].tolist() == [0, 0, 0, 2]
    # the next round of battle 0 starts with zero counts; battle 1 keeps counting
    rec.count_choices(step_td(acts, every))
    assert rec.round_actions["driver"][0].tolist() == [[2, 0, 0, 0, 0], [2, 0, 0, 0, 0]]
    assert rec.round_actions["driver"][1].tolist() == [[4, 0, 0, 0, 0], [2, 0, 0, 0, 0]]
    # both end: battle 0 finishes its 2 rounds and is no longer recorded
    rec.end_rounds(next_td([True, True], final, start, fought, [120, 10], [1, 0], [0] * 8))
    assert rec.done_rounds.tolist() == [2, 1] and rec.active.tolist() == [False, True]
    before = rec.team_ed.clone()
    rec.end_rounds(next_td([True, True], [0.0] * 8, start, fought, [5, 11], [1, 1], [0] * 8))
    assert rec.done_rounds.tolist() == [2, 2]
    assert torch.equal(rec.team_ed[0], before[0])  # battle 0 untouched
    rows = rec.rows(slice(0, 2))
    assert rows["replication"].tolist() == [0, 0, 1, 1] and rows["round"].tolist() == [0, 1, 0, 1]
    assert rows["decided_turn"].tolist() == [300, 120, 10, 11]
    assert rows["winner"].tolist() == [2, 1, 0, 1]
    assert rows["team_ed"].shape == (4, T) and rows["robot_ed"].shape == (4, N)
    assert rows["actions_driver"].shape == (4, T, 5) and rows["shots"].dtype.kind == "i"
    assert rows["team_ed"][3].tolist() == [(-100 / 300 - 100 / 50) / 2, -100 / 300]  # all dead


def test_pickling_keeps_only_the_played_rounds_and_restores_them(tmp_path):
    import io

    rec = RoundRecorder(3, 1500, 2, 5, torch.float64, "cpu")
    rec.done_rounds[:] = torch.tensor([2, 0, 1])
    rec.team_ed[0, :2] = torch.tensor([[0.5, -0.25], [0.125, 1.0]])
    rec.robot_ed[2, 0, 7] = -3.0
    rec.counts["hits"][0, 1, 4] = 9
    rec.actions["driver"][2, 0, 1, 3] = 5
    rec.round_actions["gunner"][1, 0, 2] = 4
    buf = io.BytesIO()
    torch.save(rec, buf)
    assert buf.tell() < 50_000  # 2 of 1500 rounds, not the full [B, 1500, ...] tensors
    back = torch.load(io.BytesIO(buf.getvalue()), weights_only=False)
    for name in ("done_rounds", "team_ed", "robot_ed", "decided_turn", "winner"):
        assert torch.equal(getattr(back, name), getattr(rec, name)), name
    for group in ("counts", "actions", "round_actions"):
        for key, value in getattr(rec, group).items():
            assert torch.equal(getattr(back, group)[key], value), (group, key)
    assert back.team_ed.shape == (3, 1500, 2) and rec.team_ed.shape == (3, 1500, 2)  # the live one untouched
