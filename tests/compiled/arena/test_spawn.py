"""The compiled round start against ``paltorch.arena.spawn.start_round``: every field, bit for bit."""

from __future__ import annotations

import math
from dataclasses import fields

import torch

from paltorch.arena import Arena, ArenaConfig, ArenaState, Commands
from paltorch.arena.spawn import start_round
from paltorch.compiled.arena import start_round_state


def _assert_same_state(a: ArenaState, b: ArenaState) -> None:
    for f in fields(ArenaState):
        x, y = getattr(a, f.name), getattr(b, f.name)
        assert x.dtype == y.dtype, f.name
        assert torch.equal(x, y) or (x.is_floating_point() and torch.equal(torch.nan_to_num(x), torch.nan_to_num(y))), (
            f.name
        )


def _played(num_battles: int, seed: int, teams=None, turns: int = 5) -> ArenaState:
    """A state some turns into its first round (time > 0), with bullets in flight."""
    cfg = (
        ArenaConfig(num_battles=num_battles, seed=seed)
        if teams is None
        else ArenaConfig(num_battles=num_battles, seed=seed, teams=teams)
    )
    arena = Arena(cfg)
    state = arena.reset()
    c = Commands.idle(num_battles, arena.config.num_robots)
    c.distance[:] = 50.0
    c.set_distance[:] = True
    c.fire_power[:] = 1.0
    c.fire[:] = True
    for _ in range(turns):
        state, _ = arena.step(state, c)
    return state.replace(gun_heat=torch.zeros_like(state.gun_heat))


def test_random_placement_first_and_later_rounds():
    state = _played(6, seed=11)
    fresh = state.replace(time=torch.zeros_like(state.time))  # a first round: the index does not advance
    _assert_same_state(start_round_state(fresh), start_round(fresh))
    later = start_round(state)  # time > 0: round 1
    _assert_same_state(start_round_state(state), later)
    assert bool((later.round == 1).all())
    # a second restart of a played round, with a partial mask
    again = later.replace(time=torch.full_like(later.time, 7))
    mask = torch.tensor([True, False, True, False, False, True])
    _assert_same_state(start_round_state(again, mask), start_round(again, mask))


def test_given_positions_kept_unless_blocked():
    state = _played(4, seed=12, teams=[0, 0, 1, 1, None])
    n = state.num_robots
    pos = torch.full((4, n, 3), math.nan, dtype=torch.float64)
    pos[:, 0] = torch.tensor([100.0, 100.0, 0.5], dtype=torch.float64)
    pos[:, 1] = torch.tensor([120.0, 110.0, math.nan], dtype=torch.float64)  # overlaps robot 0: random
    pos[:, 2] = torch.tensor([400.0, 300.0, math.nan], dtype=torch.float64)  # free: kept, random heading
    pos[1, 3] = torch.tensor([400.0, 330.0, 1.0], dtype=torch.float64)  # overlaps robot 2 in battle 1 only
    pos[2, 4] = torch.tensor([18.0, 18.0, 0.0], dtype=torch.float64)
    mask = torch.tensor([True, True, True, False])
    got, want = start_round_state(state, mask, pos), start_round(state, mask, pos)
    _assert_same_state(got, want)
    assert float(got.x[0, 0]) == 100.0 and float(got.heading[0, 0]) == 0.5
    assert float(got.x[0, 1]) != 120.0 and float(got.x[0, 2]) == 400.0
    assert float(got.energy[0, 0]) == 200.0  # the leader
    assert torch.equal(got.x[3], state.x[3])  # not restarted


def test_absent_robots_and_droids():
    arena = Arena(
        ArenaConfig(num_battles=3, seed=13, teams=[0, 0, 1, None], kinds=["advanced", "droid", "droid", "advanced"])
    )
    state = arena.reset()
    state = state.replace(present=torch.tensor([[True] * 4, [True, True, False, True], [True, False, True, True]]))
    got, want = start_round_state(state), start_round(state)
    _assert_same_state(got, want)
    assert float(got.energy[0, 1]) == 120.0 and float(got.energy[0, 2]) == 220.0
    assert not bool(got.alive[1, 2]) and float(got.energy[1, 2]) == 0.0
