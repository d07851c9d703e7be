"""``learner=dqn``: TorchRL's DQN modules over the semi-Markov env, one network per replication."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict

from paltorch.learning import build
from paltorch.pal.dqn import DQNLearner, NeuralAgents, NeuralEpsilonGreedyPolicy
from paltorch.pal.personality import ROLES
from paltorch.pal.transforms import PersonalityReward

KEYS = dict(epsilon_start=1.0, epsilon_turns=300, lr=1e-3, hidden=[32], share="team", batch_size=8, buffer_size=500,
            update_every=2, updates=1, warmup=16, tau=0.05, discount="turn", double_dqn=False)  # fmt: skip


def _play(ids, opponents, turns=300, observation="features", **changes):
    env, policy, learner = build(len(ids), opponents, learner="dqn", neural={**KEYS, **changes}, gamma=0.9,
                                 epsilon=0.05, seed=3, battle_ids=ids, backend="numba", observation=observation,
                                 max_round_turns=80)  # fmt: skip
    td = env.reset()
    steps = []
    for _ in range(turns):
        policy(td)
        out, td = env.step_and_maybe_reset(td)
        learner.update(out)
        steps.append(out)
    return learner, steps


@pytest.mark.parametrize(("discount", "power"), [("action", 1), ("turn", 5)])
def test_the_target_discounts_per_action_or_per_turn(discount, power):
    """A 5-turn action: ``r + gamma max Q'(s')`` per action, ``r + gamma^5 max Q'(s')`` per turn; none at terminal."""
    agents = NeuralAgents(1, 2, 5, "table2", "team", [8], 0, torch.arange(1))
    learner = DQNLearner(agents, gamma=0.9, discount=discount)
    loss = learner.losses["driver"]
    g, k = agents.groups, 3
    sample = TensorDict({
        "observation": torch.zeros(g, k, dtype=torch.int64), "action": torch.zeros(g, k, dtype=torch.int64),
        ("next", "observation"): torch.full((g, k), 7, dtype=torch.int64),
        ("next", "reward"): torch.full((g, k, 1), 2.0),
        ("next", "done"): torch.tensor([False, False, True]).expand(g, k)[..., None].clone(),
        ("next", "terminated"): torch.tensor([False, False, True]).expand(g, k)[..., None].clone(),
    }, [g, k])  # fmt: skip
    if discount == "turn":
        sample["steps_to_next_obs"] = torch.full((g, k, 1), 5, dtype=torch.int64)
    with loss.target_value_network_params.to_module(loss.value_network):
        q_next = agents.values("driver", torch.full((1, 2, 5), 7, dtype=torch.int64)).amax(-1)  # [1, 2, 5]
    target = loss.value_estimator.value_estimate(sample.clone(), target_params=loss.target_value_network_params)
    expected = 2.0 + 0.9**power * q_next.view(g, 5)[:, :k]
    expected[:, 2] = 2.0  # terminal: no bootstrap
    torch.testing.assert_close(target.squeeze(-1), expected)


def test_transitions_are_the_completed_actions_with_their_duration():
    """Every stored transition: the observation and action when the agent chose, the adjusted reward and
    observation at completion, the turns in between; counted against the env's own outputs."""
    learner, steps = _play([0, 1], ["static", "learning"], turns=120, warmup=10_000)
    chosen, expected = {}, {role: 0 for role in ROLES}
    for out in steps:
        for role in ROLES:
            for agent in out[role, "mask"].reshape(-1).nonzero()[:, 0].tolist():
                chosen[role, agent] = (int(out["turn"].view(-1)[agent // 10]),
                                       out[role, "features"].reshape(-1, 131)[agent].clone())  # fmt: skip
            done = out["next", role, "completed"].reshape(-1).nonzero()[:, 0]
            expected[role] += done.numel()
    for role in ROLES:
        writer = learner.writers[role]
        assert int(writer.counts.sum()) == expected[role] > 0
        mem = learner.replay(role).storage._storage
        held = torch.cat([torch.arange(g * 500, g * 500 + int(c)) for g, c in enumerate(writer.counts)])
        steps_ = mem["steps_to_next_obs"][held]
        assert bool((steps_ >= 1).all())
        assert bool((mem["group"][held] == held // 500).all())  # each transition in its own network's ring
    # the last step's completions, one by one
    out = steps[-1]
    for role in ROLES:
        done = out["next", role, "completed"].reshape(-1).nonzero()[:, 0]
        data = learner.transitions(role, out, out["next", role, "completed"])
        for row, agent in enumerate(done.tolist()):
            turn, features = chosen[role, agent]
            assert int(data["steps_to_next_obs"][row]) == int(out["next", "turn"].view(-1)[agent // 10]) - turn
            assert torch.equal(data["features"][row], features)
            assert float(data["next", "reward"][row]) == pytest.approx(
                float(out["next", role, "reward"].reshape(-1)[agent])
            )


def test_two_personalities_give_different_updates_from_the_same_batch():
    """No normalisation cancels Eq. 3: the same base rewards, adjusted for FN and for TS, move the networks apart,
    and personality none learns from the base reward itself."""
    b = 1
    grads = {}
    for name in ("none", "FN", "TS"):
        agents = NeuralAgents(b, 2, 5, "table2", "team", [8], 0, torch.arange(b))
        learner = DQNLearner(agents, gamma=0.9, batch_size=5)
        transform = PersonalityReward({r: [[name, "none"]] for r in ROLES})
        g, k = agents.groups, 5  # the sample holds one transition of every agent: [G, K] = [B T, R]
        action = torch.tensor([0, 1, 2, 3, 1]).expand(g, k).clone()
        factor = transform.factor("commander", action.view(b, 2, k)).view(g, k, 1)  # Eq. 3, per agent
        data = TensorDict({
            "observation": torch.arange(g * k).view(g, k) % 72, "action": action,
            ("next", "observation"): torch.zeros(g, k, dtype=torch.int64),
            ("next", "reward"): (3.0 * factor).to(torch.float32), ("next", "done"): torch.ones(g, k, 1, dtype=torch.bool),
            ("next", "terminated"): torch.ones(g, k, 1, dtype=torch.bool), "valid": torch.ones(g, k, dtype=torch.bool),
        }, [g, k])  # fmt: skip
        loss = learner.losses["commander"](data)["loss"]
        loss.backward()
        grads[name] = agents.actors["commander"].module[0].module[1].weights[-1].grad.clone()
    assert not torch.equal(grads["FN"], grads["TS"])
    assert not torch.equal(grads["FN"], grads["none"]) and not torch.equal(grads["TS"], grads["none"])


def test_a_battles_networks_do_not_depend_on_the_rest_of_the_batch():
    """Battle 1 played alone learns the same networks, bit for bit, as in a batch of three (init, exploration,
    replay and Adam's step count are its own)."""
    three, _ = _play([0, 1, 2], ["static", "learning", "static"], turns=150)
    one, _ = _play([1], ["learning"], turns=150)
    assert int(three.gradient_steps) > 60
    a, b = three.case_networks(slice(1, 2)), one.case_networks(slice(0, 1))
    assert sorted(a) == sorted(b)
    for key in a:
        assert torch.equal(a[key], b[key]), key


def test_the_epsilon_schedule_falls_linearly_per_battle():
    agents = NeuralAgents(2, 2, 5, "table2", "team", [8], 0, torch.arange(2))
    policy = NeuralEpsilonGreedyPolicy(agents, epsilon=0.1, epsilon_start=1.0, epsilon_turns=100)
    assert policy.current_epsilon().tolist() == [1.0, 1.0]
    policy.calls.fill_(50)
    assert policy.current_epsilon().tolist() == pytest.approx([0.55, 0.55])
    policy.calls.fill_(500)
    assert policy.current_epsilon().tolist() == pytest.approx([0.1, 0.1])


def test_unknown_share_and_discount_name_the_key():
    with pytest.raises(ValueError, match=r"learner.share must be one of \['team', 'robot'\], got 'battle'"):
        NeuralAgents(1, 2, 5, "table2", "battle", [8], 0, torch.arange(1))
    agents = NeuralAgents(1, 2, 5, "table2", "robot", [8], 0, torch.arange(1))
    assert agents.groups == 10
    with pytest.raises(ValueError, match=r"learner.discount must be one of \['action', 'turn'\], got 'round'"):
        DQNLearner(agents, discount="round")


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device (learner.device=cuda)")
def test_networks_on_cuda_learn_as_on_the_cpu():
    """``learner.device=cuda``: the same initial networks, the same values, and after 40 turns of learning
    (replay and gradient steps on the GPU, the engine on the CPU) weights within float32 rounding of the CPU's."""
    learners = {}
    for device in ("cpu", "cuda"):
        learner, _ = _play([0, 1], ["static", "learning"], turns=40, device=device, warmup=8)
        learners[device] = learner
    cpu, gpu = (learners[d].case_networks(slice(0, 2)) for d in ("cpu", "cuda"))
    assert learners["cuda"].agents.device.type == "cuda" and int(learners["cuda"].gradient_steps) > 0
    for key in cpu:
        torch.testing.assert_close(gpu[key], cpu[key], rtol=1e-4, atol=1e-4)
