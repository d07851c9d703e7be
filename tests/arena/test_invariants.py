"""Invariants over long random play (DESIGN §7): inside the field, energy >= 0, no NaN, no lost shot."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import Arena, ArenaConfig
from scripts.bench import random_commands


@pytest.mark.slow
def test_random_play_1000_turns_b64():
    """The torch engine, past the first round ends (turn 805 with this seed) and restarts; the compiled
    engine plays random battles against it turn by turn (``tests/compiled/arena/test_step.py``) and
    5,000 env turns in ``tests/envs/test_soak.py``."""
    b, turns = 64, 1_000
    arena = Arena(ArenaConfig(num_battles=b, seed=7))
    state = arena.reset()
    pool = random_commands(b, 10, torch.Generator().manual_seed(7), "cpu", torch.float64)
    rounds_done = 0
    overflow = revived = torch.zeros((), dtype=torch.bool)  # collected as tensors: no sync per turn
    for t in range(turns):
        alive_before = state.alive
        state, ev = arena.step(state, pool[t % len(pool)], validate=False)
        overflow = overflow | ev.bullet_overflow.any()
        revived = revived | (state.alive & ~alive_before).any()
        if t % 25 == 0 or t == turns - 1:
            alive = state.alive
            assert bool(((state.x >= 18) & (state.x <= 782) & (state.y >= 18) & (state.y <= 582))[alive].all())
            assert bool((state.energy >= 0).all())
            for name in ("x", "y", "heading", "gun_heading", "radar_heading", "velocity", "energy", "gun_heat"):
                assert bool(torch.isfinite(getattr(state, name)).all()), name
            assert bool(torch.isfinite(state.bullet_x[state.bullet_active]).all())
        done = state.round_done
        rounds_done += int(done.sum())
        state = arena.next_round(state, done)
    assert not bool(overflow), "bullet slots overflowed"
    assert not bool(revived), "a dead robot came back within a round"
    assert rounds_done > 0  # rounds end (the inactivity rule at the latest) and restart
