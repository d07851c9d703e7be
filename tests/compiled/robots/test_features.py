"""The compiled features (``paltorch.compiled.robots.features``) against ``paltorch.robots.features``."""

from __future__ import annotations

import numpy as np
import torch

from paltorch.compiled.robots.features import features_of
from paltorch.envs import BattleEnv
from paltorch.robots.features import num_features, robot_features
from paltorch.robots.programs import NUM_ACTIONS, ROLES


def test_the_compiled_features_are_the_torch_features_on_played_turns():
    """Every turn of 160, 6 battles (both opponents, deaths and new rounds among them): the compiled twin's
    float32 vectors equal the torch function's on the same perception, but for the last float32 bit of
    a value whose float64 sin / cos differed in its last bit (C library against SLEEF)."""
    b = 6
    env = BattleEnv(num_battles=b, opponent=["static", "learning"] * 3, seed=2, backend="numba",
                    observation="features", max_round_turns=100)  # fmt: skip
    g = torch.Generator().manual_seed(4)
    td = env.reset()
    out = np.zeros((b, 10, num_features(5)), np.float32)
    exact = total = 0
    for _ in range(160):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        _, td = env.step_and_maybe_reset(td)
        c = env._compiled
        features_of(c, 800.0, 600.0, out)
        mine = torch.from_numpy(out)
        ref = robot_features(c.perception, c.state, 800.0, 600.0)
        torch.testing.assert_close(mine, ref, rtol=0, atol=1.2e-7)  # one float32 ulp of a value in [-1, 1]
        exact += int((mine == ref).sum())
        total += mine.numel()
        assert torch.equal(td["commander", "features"].reshape(b, 10, -1), mine)  # what the env gave (after resets)
    assert exact / total > 0.9999
