"""``BattleEnv(backend="pymunk")`` plays the same battles as the torch geometry (DESIGN §7, issue 6)."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import Arena, ArenaConfig
from paltorch.envs import BattleEnv
from paltorch.robots.programs import NUM_ACTIONS, ROLES


def _rollout(backend: str, turns: int) -> torch.Tensor:
    env = BattleEnv(num_battles=2, opponent=["static", "learning"], seed=4, backend=backend, max_round_turns=60)
    g = torch.Generator().manual_seed(0)
    td = env.reset()
    trace = []
    for _ in range(turns):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        out, td = env.step_and_maybe_reset(td)
        s = env.state
        trace.append(torch.stack([s.x, s.y, s.energy, s.heading, s.gun_heat]))
    return torch.stack(trace)


@pytest.mark.slow
def test_pymunk_backend_rollout_equals_torch():
    """80 turns of two battles (static and learning opponent, a truncated round included) agree bit for bit."""
    assert torch.equal(_rollout("torch", 80), _rollout("pymunk", 80))


def test_backend_is_checked():
    with pytest.raises(ValueError, match=r"arena.backend must be one of \['numba', 'torch', 'pymunk'\]"):
        BattleEnv(num_battles=1, backend="box2d")
    with pytest.raises(ValueError, match=r"arena.backend must be one of"):
        Arena(ArenaConfig(backend="Torch"))
