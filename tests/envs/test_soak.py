"""A random-policy soak: 5,000 turns at B = 32 (186 rounds, about six per battle) hold the invariants (DESIGN §7)."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena.constants import ROBOT_HALF_WIDTH
from paltorch.envs import BattleEnv
from paltorch.robots.programs import NUM_ACTIONS, ROLES


@pytest.mark.slow
def test_random_policy_soak_holds_invariants():
    b, turns = 32, 5_000
    env = BattleEnv(num_battles=b, opponent=["static", "learning"] * (b // 2), seed=123)
    g = torch.Generator().manual_seed(0)
    td = env.reset()
    rounds = torch.zeros(b, dtype=torch.int64)
    bad = {
        name: torch.zeros((), dtype=torch.bool)
        for name in ("overflow", "nan", "energy", "field", "reward", "mask", "state", "dead")
    }
    for _ in range(turns):  # violations are collected as tensors and checked at the end (no per-turn syncs)
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        out, td = env.step_and_maybe_reset(td)
        s, ev, nxt = env.state, env.last_events, out["next"]
        live = s.alive
        bad["overflow"] |= ev.bullet_overflow.any()
        bad["nan"] |= ~(torch.isfinite(s.x).all() & torch.isfinite(s.energy).all() & torch.isfinite(s.velocity).all())
        bad["energy"] |= (s.energy < 0).any()
        outside = (
            (s.x < ROBOT_HALF_WIDTH)
            | (s.x > 800 - ROBOT_HALF_WIDTH)
            | (s.y < ROBOT_HALF_WIDTH)
            | (s.y > 600 - ROBOT_HALF_WIDTH)
        )
        bad["field"] |= (outside & live).any()
        dead = ~nxt["robots", "alive"]
        for role in ROLES:
            g_next = nxt[role]
            bad["reward"] |= ~torch.isfinite(g_next["reward"]).all()
            bad["mask"] |= (g_next["mask"] & ~g_next["completed"]).any()
            bad["state"] |= ((g_next["observation"] < 0) | (g_next["observation"] >= 72)).any()
            bad["dead"] |= (g_next["mask"] & dead).any()
        rounds += nxt["done"].squeeze(-1).to(torch.int64)
    assert not any(bool(v) for v in bad.values()), {k: bool(v) for k, v in bad.items()}
    assert int(rounds.sum()) >= 2 * b, "battles finish rounds and go on"
