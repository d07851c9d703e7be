"""Batch independence, determinism, and the global RNG left alone (DESIGN §7)."""

from __future__ import annotations

from dataclasses import fields

import pytest
import torch

from paltorch.arena import Arena, ArenaConfig, ArenaState, Commands
from scripts.bench import random_commands


def _rollout(arena: Arena, state: ArenaState, pool: list[Commands], turns: int) -> ArenaState:
    for i in range(turns):
        state, _ = arena.step(state, pool[i % len(pool)])
        if i % 20 == 19:
            state = arena.next_round(state)
    return state


def _index_commands(c: Commands, idx: slice) -> Commands:
    return Commands(**{f.name: getattr(c, f.name)[idx] for f in fields(c)})


def _assert_equal_states(a: ArenaState, b: ArenaState) -> None:
    for f in fields(ArenaState):
        assert torch.equal(getattr(a, f.name), getattr(b, f.name)), f.name


@pytest.mark.slow
def test_n_battles_of_one_equal_one_batch_of_n():
    b = 6
    pool = random_commands(b, 10, torch.Generator().manual_seed(3), "cpu", torch.float64)
    full = Arena(ArenaConfig(num_battles=b, seed=11, inactivity_time=40))
    big = _rollout(full, full.reset(), pool, 120)
    for i in range(b):
        one = Arena(ArenaConfig(num_battles=1, seed=11, inactivity_time=40), battle_ids=torch.tensor([i]))
        small = _rollout(one, one.reset(), [_index_commands(c, slice(i, i + 1)) for c in pool], 120)
        _assert_equal_states(small, big.index(slice(i, i + 1)))


def test_same_seed_same_numbers_global_rng_untouched():
    pool = random_commands(8, 10, torch.Generator().manual_seed(0), "cpu", torch.float64)
    arena = Arena(ArenaConfig(num_battles=8, seed=5))
    torch.manual_seed(123)
    before = torch.random.get_rng_state()
    a = _rollout(arena, arena.reset(), pool, 80)
    assert torch.equal(before, torch.random.get_rng_state())
    torch.manual_seed(999)  # the global RNG must not matter
    b = _rollout(arena, arena.reset(), pool, 80)
    _assert_equal_states(a, b)
    other = arena.reset(seed=6)
    assert not torch.equal(other.x, arena.reset().x)


def test_partial_round_start_leaves_other_battles_alone():
    arena = Arena(ArenaConfig(num_battles=4, seed=2))
    pool = random_commands(4, 10, torch.Generator().manual_seed(1), "cpu", torch.float64)
    s = _rollout(arena, arena.reset(), pool, 30)
    mask = torch.tensor([True, False, True, False])
    r = arena.next_round(s, mask)
    keep = ~mask
    assert torch.equal(r.x[keep], s.x[keep]) and torch.equal(r.time[keep], s.time[keep])
    assert (r.time[mask] == 0).all() and (r.round[mask] == 1).all() and (r.gun_heat[mask] == 3.0).all()
    assert not torch.equal(r.x[0], s.x[0])


def test_a_restarted_battle_starts_where_a_full_restart_puts_it():
    """Partial round starts place only the restarted battles; their spots equal a full restart's."""
    arena = Arena(ArenaConfig(num_battles=5, seed=9))
    pool = random_commands(5, 10, torch.Generator().manual_seed(2), "cpu", torch.float64)
    s = _rollout(arena, arena.reset(), pool, 10)
    mask = torch.tensor([False, True, False, True, True])
    part, full = arena.next_round(s, mask), arena.next_round(s, torch.ones(5, dtype=torch.bool))
    for name in ("x", "y", "heading", "gun_heading", "box_x", "energy", "round", "time"):
        assert torch.equal(getattr(part, name)[mask], getattr(full, name)[mask]), name
        assert torch.equal(getattr(part, name)[~mask], getattr(s, name)[~mask]), name
