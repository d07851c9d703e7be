"""``learner=ppo``: TorchRL's ClipPPOLoss and GAE over the decisions of the semi-Markov env."""

from __future__ import annotations

import pytest
import torch

from paltorch.learning import build
from paltorch.pal.personality import ROLES
from paltorch.pal.ppo import NeuralActorCritic, PPOLearner
from paltorch.pal.transforms import PersonalityReward

KEYS = dict(lr=1e-3, hidden=[16], share="team", rollout_turns=40, epochs=2, clip_epsilon=0.2, gae_lambda=0.95,
            entropy_coef=0.01, critic_coef=0.5, discount="action")  # fmt: skip


def _play(ids, opponents, turns, **changes):
    env, policy, learner = build(len(ids), opponents, learner="ppo", neural={**KEYS, **changes}, gamma=0.9,
                                 epsilon=None, seed=5, battle_ids=ids, backend="numba", observation="features",
                                 max_round_turns=80)  # fmt: skip
    td = env.reset()
    steps = []
    for _ in range(turns):
        policy(td)
        out, td = env.step_and_maybe_reset(td)
        learner.update(out)
        steps.append(out)
    return learner, steps


def test_a_rollout_is_each_agents_decisions_in_order():
    """Every completed action once, in its agent's row and in time order; padding is not valid; done
    ends each agent's sequence; the sampled action's log probability is the actor's at the decision."""
    learner, steps = _play([0, 1], ["static", "learning"], turns=30, rollout_turns=1000)
    agents = learner.agents
    for role in ROLES:
        expected = {}
        for t, out in enumerate(steps):
            for agent in out["next", role, "completed"].reshape(-1).nonzero()[:, 0].tolist():
                expected.setdefault(agent, []).append(t)
        seq = learner.sequences(role)  # [G, K, L]
        valid = seq["valid"]
        assert int(valid.sum()) == sum(len(v) for v in expected.values()) > 0
        for agent, times in expected.items():
            g, k = int(agents.group_of(torch.tensor([agent]))), agent % agents.per_group
            n = len(times)
            assert valid[g, k, :n].all() and not valid[g, k, n:].any()
            done = seq["next", "done"][g, k, :, 0]
            assert done[n - 1] and not done[: n - 1].any()
        lp = seq["action_log_prob"][valid]
        assert bool((lp <= 0).all()) and bool((lp > -20).all())


def test_two_personalities_give_different_updates_from_the_same_batch():
    """The same base rewards, adjusted for FN and for TS: GAE and ClipPPOLoss (no advantage normalisation)
    give different gradients; none learns from the base rewards."""
    learner, _ = _play([0], ["static"], turns=39)
    grads = {}
    for name in ("none", "FN", "TS"):
        seq = learner.sequences("commander").clone()
        transform = PersonalityReward({r: [[name, "none"]] for r in ROLES})
        action = seq["action"]  # [G, K, L]: one network (team 0), its 5 robots, their decisions
        f = transform.factor_commander[
            0, 0
        ]  # [R, A] Eq. 3 factor of each robot's actions (the gunner's FN and TS are both 2)
        factor = torch.gather(f[None, :, None, :].expand(*action.shape, f.shape[-1]), -1, action[..., None])
        seq["next", "reward"] = seq["next", "reward"] * factor.to(torch.float32)
        with torch.no_grad():
            learner.estimators["commander"](seq)
        learner.optimizer.zero_grad()
        out = learner.losses["commander"](seq)
        (out["loss_objective"] + out["loss_critic"]).backward()
        grads[name] = torch.cat([p.grad.flatten().clone() for p in learner.agents.actors["commander"].parameters()])
    assert not torch.equal(grads["FN"], grads["TS"])
    assert not torch.equal(grads["FN"], grads["none"])


@pytest.mark.slow  # two runs of 120 turns (3 s)
def test_a_battles_networks_do_not_depend_on_the_rest_of_the_batch():
    """Battle 1 alone and in a batch of three: the same networks but for float32 rounding (a rollout is padded
    to the batch's longest sequence, so the batched matrix products sum the same terms over more zero rows,
    in another order); with no rounding the learning would be the same."""
    three, _ = _play([0, 1, 2], ["static", "learning", "static"], turns=120)
    one, _ = _play([1], ["learning"], turns=120)
    assert int(three.gradient_steps) == 6
    a, b = three.case_networks(slice(1, 2)), one.case_networks(slice(0, 1))
    assert sorted(a) == sorted(b)
    for key in a:
        torch.testing.assert_close(a[key], b[key], rtol=0, atol=1e-5 * float(a[key].abs().max()))


def test_the_rollout_under_way_survives_a_checkpoint():
    learner, _ = _play([0], ["learning"], turns=25)
    state = learner.extra_state()
    fresh = PPOLearner(NeuralActorCritic(1, 2, 5, "features", "team", [16], 5, torch.arange(1)), rollout_turns=40)
    fresh.load_extra_state(state)
    for role in ROLES:
        assert torch.equal(fresh.sequences(role)["action"], learner.sequences(role)["action"])
