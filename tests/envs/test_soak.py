"""A random-policy soak: 10,000 turns at B = 32 hold the invariants (DESIGN §7)."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena.constants import ROBOT_HALF_WIDTH
from paltorch.envs import BattleEnv
from paltorch.robots.programs import NUM_ACTIONS, ROLES


@pytest.mark.slow
def test_random_policy_soak_holds_invariants():
    b, turns = 32, 10_000
    env = BattleEnv(num_battles=b, opponent=["static", "learning"] * (b // 2), seed=123)
    g = torch.Generator().manual_seed(0)
    td = env.reset()
    rounds = torch.zeros(b, dtype=torch.int64)
    for _ in range(turns):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        out, td = env.step_and_maybe_reset(td)
        s, ev = env.state, env.last_events
        nxt = out["next"]
        assert not ev.bullet_overflow.any()
        assert torch.isfinite(s.x).all() and torch.isfinite(s.energy).all() and torch.isfinite(s.velocity).all()
        assert (s.energy >= 0).all()
        live = s.alive
        assert (s.x[live] >= ROBOT_HALF_WIDTH).all() and (s.x[live] <= 800 - ROBOT_HALF_WIDTH).all()
        assert (s.y[live] >= ROBOT_HALF_WIDTH).all() and (s.y[live] <= 600 - ROBOT_HALF_WIDTH).all()
        for role in ROLES:
            g_next = nxt[role]
            assert torch.isfinite(g_next["reward"]).all()
            assert not (g_next["mask"] & ~g_next["completed"]).any()
            assert ((g_next["observation"] >= 0) & (g_next["observation"] < 72)).all()
            dead = ~nxt["robots", "alive"]
            assert not g_next["mask"][dead].any()
        rounds += nxt["done"].squeeze(-1).to(torch.int64)
    assert int(rounds.sum()) >= b, "every battle finishes rounds"
