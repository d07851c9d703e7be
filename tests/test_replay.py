"""``paltorch.replay`` with a neural learner: the replay's networks are the trained ones, row for
row, and the round it plays is the one those networks choose."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from paltorch.learning import build
from paltorch.pal.personality import ROLES
from paltorch.replay import replay_env, replication_networks
from paltorch.robots.tactics import Tactics
from tests.pal.test_dqn import KEYS as DQN_KEYS
from tests.pal.test_ppo import KEYS as PPO_KEYS

ARENA = {"max_round_turns": 80, "backend": "numba"}
LEARNERS = {"dqn": {"name": "dqn", "epsilon": 0.0, **DQN_KEYS}, "ppo": {"name": "ppo", **PPO_KEYS}}


def _trained(name: str, opponents: list[str], turns: int = 60):
    """A learner over ``len(opponents)`` battles after ``turns`` turns of learning."""
    keys = LEARNERS[name]
    env, policy, learner = build(len(opponents), opponents, learner=name, neural=keys, gamma=0.9, epsilon=0.0,
                                 seed=5, observation="features", **ARENA)  # fmt: skip
    td = env.reset()
    for _ in range(turns):
        policy(td)
        out, td = env.step_and_maybe_reset(td)
        learner.update(out)
    return learner


@pytest.mark.parametrize("name", ["dqn", "ppo"])
def test_a_replication_replays_with_its_own_trained_networks(name):
    """Replication 1 of a 3-battle case (learning opponent: two networks per battle and role): the
    replay env's networks are that battle's, and give its values."""
    opponents = ["learning"] * 3
    learner = _trained(name, opponents)
    case = learner.case_networks(slice(0, 3))
    shown = replication_networks(case, 3, 1)
    assert all(torch.equal(shown[k], v) for k, v in learner.case_networks(slice(1, 2)).items())
    ids = torch.tensor([1])
    env, policy = replay_env(["learning"], {r: ["none"] for r in ROLES}, shown, ids, ARENA,
                             dataclasses.asdict(Tactics()), seed=5, learner=LEARNERS[name], observation="features")  # fmt: skip
    td = env.reset()
    obs = td.get(("commander", "features"))  # [1, T, R, F]
    trained, replayed = learner.agents, policy.agents
    head = (lambda a, o: a.values("commander", o)) if name == "dqn" else (lambda a, o: a.logits("commander", o))
    mine = head(trained, obs.expand(3, *obs.shape[1:]).contiguous())[1:2]
    torch.testing.assert_close(head(replayed, obs), mine, rtol=0, atol=0)
    policy(td)
    assert td.get(("commander", "action")).shape == (1, 2, 5)


def test_networks_of_another_shape_are_refused_with_the_key():
    learner = _trained("dqn", ["static", "static"], turns=4)
    shown = replication_networks(learner.case_networks(slice(0, 2)), 2, 0)
    shown["driver/weights.0"] = shown["driver/weights.0"][..., :3]
    with pytest.raises(ValueError, match=r"networks\['driver/weights.0'\] must have shape"):
        replay_env(["static"], {r: ["none"] for r in ROLES}, shown, torch.tensor([0]), ARENA,
                   dataclasses.asdict(Tactics()), learner=LEARNERS["dqn"], observation="features")  # fmt: skip
    with pytest.raises(ValueError, match="do not split into 3 replications"):
        replication_networks(learner.case_networks(slice(0, 2)), 3, 0)
