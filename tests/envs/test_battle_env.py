"""BattleEnv: specs, rollouts with partial resets, ignored actions, determinism, batch independence,
bad input."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from paltorch.envs import BattleEnv
from paltorch.robots.programs import ROLES


@pytest.mark.parametrize("opponent", ["static", "learning"])
def test_check_env_specs(opponent):
    check_env_specs(BattleEnv(num_battles=4, opponent=opponent))


def test_specs_layout():
    env = BattleEnv(num_battles=3, opponent="learning")
    assert env.batch_size == torch.Size([3])
    assert env.action_keys == [("commander", "action"), ("driver", "action"), ("gunner", "action")]
    assert env.full_action_spec["driver", "action"].space.n == 5
    assert env.full_observation_spec["gunner", "observation"].space.n == 72
    assert env.full_reward_spec["commander", "reward"].shape == (3, 2, 5, 1)
    assert env.full_done_spec["done"].shape == (3, 1)


def _random_rollout(env: BattleEnv, steps: int, seed: int = 0):
    """Manual loop with random actions from a local generator (the global RNG is not touched)."""
    g = torch.Generator().manual_seed(seed)
    td = env.reset()
    dones, outs = [], []
    for _ in range(steps):
        for role in ROLES:
            n = env.full_action_spec[role, "action"].space.n
            td[role, "action"] = torch.randint(n, td[role, "mask"].shape, generator=g)
        out, td = env.step_and_maybe_reset(td)
        outs.append(out)
        dones.append(out["next", "done"].squeeze(-1))
    return outs, torch.stack(dones)


def test_rollout_finishes_rounds_and_resets_them():
    env = BattleEnv(num_battles=3, opponent="static", seed=1)
    outs, dones = _random_rollout(env, 2000)
    assert int(dones.sum()) >= 3, "rounds end within 2,000 turns"
    # after a done, that battle's next step is turn 1 of a new round; the others go on
    t, b = torch.nonzero(dones)[0].tolist()
    nxt = outs[t + 1]
    assert int(nxt["turn"][b]) == 0 and int(nxt["next", "turn"][b]) == 1
    assert int(nxt["round"][b]) == int(outs[t]["round"][b]) + 1
    other = [i for i in range(3) if not dones[t, i]]
    for i in other:
        assert int(nxt["turn"][i]) == int(outs[t]["next", "turn"][i])


def test_torchrl_rollout_with_partial_resets():
    env = BattleEnv(num_battles=2, opponent="learning", max_round_turns=30, seed=2)
    torch.manual_seed(0)
    data = env.rollout(100, break_when_any_done=False)
    assert data.batch_size == torch.Size([2, 100])
    assert int(data["next", "truncated"].sum()) >= 4  # each battle cut every 30 turns
    assert data["commander", "observation"].shape == (2, 100, 2, 5)


def test_static_opponent_agents_never_act():
    env = BattleEnv(num_battles=2, opponent="static")
    outs, _ = _random_rollout(env, 50)
    for out in outs:
        for role in ROLES:
            assert not out["next", role, "mask"][:, 1].any()
            assert (out["next", role, "reward"][:, 1] == 0).all()


def test_actions_of_busy_agents_are_ignored():
    """Changing the action of an agent whose mask is False changes nothing."""

    def run(tamper: bool):
        env = BattleEnv(num_battles=2, opponent="learning", seed=5)
        g = torch.Generator().manual_seed(0)
        td = env.reset()
        xs = []
        for _ in range(60):
            for role in ROLES:
                n = env.full_action_spec[role, "action"].space.n
                a = torch.randint(n, td[role, "mask"].shape, generator=g)
                if tamper:
                    a = torch.where(td[role, "mask"], a, (a + 1) % n)
                td[role, "action"] = a
            _, td = env.step_and_maybe_reset(td)
            xs.append(env.state.x.clone())
        return torch.stack(xs)

    assert torch.equal(run(False), run(True))


def test_masks_follow_completions():
    env = BattleEnv(num_battles=2, opponent="learning", seed=3)
    outs, _ = _random_rollout(env, 100)
    first = outs[0]
    for role in ROLES:
        assert first[role, "mask"].all(), "everyone chooses after a reset"
    for out in outs[1:]:
        for role in ROLES:
            nxt = out["next", role]
            chosen_again = nxt["mask"] & ~nxt["completed"]
            assert not chosen_again.any(), "an agent chooses again only after its action completed"
            assert (nxt["reward"].squeeze(-1)[~nxt["completed"]] == 0).all()


def _trajectory(num_battles: int, battle_ids, steps=150):
    env = BattleEnv(num_battles=num_battles, opponent="learning", seed=11, battle_ids=battle_ids)
    td = env.reset()
    energies = []
    for t in range(steps):
        for role in ROLES:
            n = env.full_action_spec[role, "action"].space.n
            td[role, "action"] = torch.full(td[role, "mask"].shape, t % n)
        out, td = env.step_and_maybe_reset(td)
        energies.append(out["next", "robots", "energy"])
    return torch.stack(energies, 1)  # [B, T, 2, 5]


def test_determinism_and_batch_independence():
    a = _trajectory(3, [0, 1, 2])
    assert torch.equal(a, _trajectory(3, [0, 1, 2]))
    alone = _trajectory(1, [1])
    assert torch.equal(a[1:2], alone), "battle 1 does not depend on the rest of the batch"
    assert not torch.equal(a[0], a[1])


def test_mixed_opponents_in_one_batch():
    env = BattleEnv(num_battles=2, opponent=["static", "learning"])
    td = env.reset()
    assert not td["driver", "mask"][0, 1].any() and td["driver", "mask"][1, 1].all()
    assert env.state.is_droid[0, 6:].all() and not env.state.is_droid[1].any()
    assert float(env.state.energy[0, 6]) == 120.0 and float(env.state.energy[1, 6]) == 100.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"opponent": "random"}, "opponent must be one of"),
        ({"opponent": ["static", "nope"], "num_battles": 2}, r"opponent\[1\] must be one of"),
        ({"tactics": {"move_distance": -5}}, "tactics.move_distance"),
        ({"tactics": {"fire_power": 3.5}}, "tactics.fire_power"),
        ({"tactics": {"fire_pwr": 3}}, "unknown tactics key"),
        ({"width": 300}, "arena.width"),
        ({"robots_per_team": 0}, "robots_per_team"),
    ],
)
def test_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        BattleEnv(**kwargs)


def test_set_seed_restarts_battles():
    env = BattleEnv(num_battles=2, opponent="static")
    env.set_seed(7)
    a = env.reset()["robots", "energy"].clone()
    x7 = env.state.x.clone()
    env.set_seed(8)
    env.reset()
    assert not torch.equal(x7, env.state.x)
    env.set_seed(7)
    env.reset()
    assert torch.equal(x7, env.state.x) and isinstance(a, torch.Tensor)


def test_reset_td_is_full_batch():
    env = BattleEnv(num_battles=2)
    td = env.reset()
    for role in ROLES:
        td[role, "action"] = torch.zeros(td[role, "mask"].shape, dtype=torch.int64)
    env.step(td)
    td = env.reset(TensorDict({"_reset": torch.tensor([[True], [False]])}, batch_size=[2]))
    assert td.batch_size == torch.Size([2]) and int(env.state.round[0]) == 1 and int(env.state.round[1]) == 0


def test_round_figures_freeze_at_the_decisive_turn():
    """With Robocode's 150-turn tail, energy_final and turns_fought stop at the decision."""
    env = BattleEnv(num_battles=2, opponent="static", round_tail_turns=150, seed=9)
    outs, dones = _random_rollout(env, 3000)
    t, b = torch.nonzero(dones)[0].tolist()
    end = outs[t]["next"]
    decided = int(end["turn"][b]) - 150  # the round ends after the full tail
    robots = end["robots"][b]
    assert int(robots["turns_fought"].max()) == decided, "a survivor fought until the decision, not the tail"
    died_before = robots["turns_fought"] < decided
    assert (robots["energy_final"][died_before] == 0).all()
    assert (robots["energy_final"] >= 0).all()


def test_a_reset_elsewhere_in_the_batch_leaves_running_actions_alone():
    """Battle 2's round ends (turn 559) while battle 4's runs on (to turn 644): the partial reset restarts
    battle 2's agents only (it once made every agent of the batch choose anew, so a battle depended on
    the rest of its batch whenever rounds ended at different turns)."""
    from paltorch.training import build, learn

    def play(ids: list[int]):
        env, policy, learner = build(len(ids), "static", {"commander": "FN"}, seed=2, battle_ids=torch.tensor(ids))
        return learn(env, policy, learner, rounds=1, loop="torchrl")  # the env's own partial resets

    batch, alone = play([2, 4]), play([4])
    assert batch.decided_turn[0, 0] < batch.decided_turn[1, 0], "battle 2 must end its round first"
    assert torch.equal(batch.team_ed[1:2], alone.team_ed)
    assert torch.equal(batch.decided_turn[1:2], alone.decided_turn)
