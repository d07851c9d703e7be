"""Learning works: on a scene whose answer is known, a gunner's Q-table comes to prefer firing."""

from __future__ import annotations

import pytest
import torch

from paltorch.envs import BattleEnv
from paltorch.pal.qtable import EpsilonGreedyPolicy, QTables, TabularQLearner
from paltorch.robots.roles import commander, driver, gunner


@pytest.mark.slow
def test_gunner_learns_to_fire_at_a_passive_enemy():
    """Team 1 neither moves nor fires; team 0 stands still and targets the closest enemy. A gunner
    then earns only by hitting (+22 for a power-3 hit, -3 for a miss, 0 for not firing): firing at
    the target (equal to leading it, the target being at rest) is the best action."""
    b = 4
    env = BattleEnv(num_battles=b, opponent="learning", seed=21, backend="numba")
    tables = QTables(b)
    policy = EpsilonGreedyPolicy(tables, epsilon=1.0, seed=21)
    learner = TabularQLearner(tables, alpha=0.2, gamma=0.0)
    td = env.reset()
    steps = 2500
    for i in range(steps):
        policy.epsilon.fill_(max(0.05, 1.0 - i / (0.6 * steps)))
        policy(td)
        for role, fixed in (("commander", commander.CLOSEST_ENEMY), ("driver", driver.DO_NOT_MOVE)):
            td[role, "action"] = torch.where(td[role, "mask"], fixed, td[role, "action"])
        team1 = torch.zeros_like(td["gunner", "mask"])
        team1[:, 1] = True
        td["gunner", "action"] = torch.where(team1, gunner.DO_NOT_FIRE, td["gunner", "action"])
        out, td = env.step_and_maybe_reset(td)
        learner.update(out)
    q = tables.tables["gunner"].detach()[:, 0]  # [B, R, S, A] of team 0
    tried = (q != 0).sum(-1) >= 3  # [B, R, S] states where most actions have been tried
    assert int(tried.sum()) >= 10
    best = q.argmax(-1)[tried]
    aim_at_target = (best == gunner.FIRE_AT_TARGET) | (best == gunner.LEAD_TARGET)
    assert aim_at_target.float().mean() > 0.8, best.tolist()
    value = q[tried].mean(0)  # [A] mean over those states
    assert value[gunner.FIRE_AT_TARGET] > value[gunner.FIRE_AT_GROUP] > value[gunner.DO_NOT_FIRE]
