"""PersonalityReward: the Eq. 3 matrix against hand-computed values, identity for none, specs."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import TransformedEnv
from torchrl.envs.utils import check_env_specs

from paltorch.envs import BattleEnv
from paltorch.pal.personality import PERSONALITIES, ROLES, TALLIES
from paltorch.pal.transforms import PersonalityReward

# 1 + A . tally, by hand from Tables 3-5 (tally order S, N, T, F; A = (A_S, A_N, A_T, A_F))
EXPECTED = {
    "commander": {"none": [1, 1, 1, 1], "TS": [1, 3, 3, 1], "TN": [2, 2, 2, 2], "FS": [2, 2, 2, 2], "FN": [3, 1, 1, 3]},
    "driver": {
        "none": [1, 1, 1, 1, 1],
        "TS": [2, 4, 4, 2, 2],
        "TN": [1, 4, 4, 4, 1],
        "FS": [3, 2, 2, 2, 3],
        "FN": [2, 2, 2, 4, 2],
    },
    "gunner": {"none": [1, 1, 1, 1], "TS": [2, 2, 2, 2], "TN": [1, 1, 3, 3], "FS": [3, 3, 1, 1], "FN": [2, 2, 2, 2]},
}


def offline_td(role_actions: dict[str, torch.Tensor], rewards: dict[str, torch.Tensor]) -> TensorDict:
    """A one-step batch ``[B=1]`` with groups ``[1, T=2, R=1]``."""
    groups = {r: TensorDict({"action": role_actions[r]}, batch_size=(1, 2, 1)) for r in ROLES}
    nxt = {r: TensorDict({"reward": rewards[r]}, batch_size=(1, 2, 1)) for r in ROLES}
    return TensorDict({**groups, "next": TensorDict(nxt, batch_size=[1])}, batch_size=[1])


@pytest.mark.parametrize("role", ROLES)
@pytest.mark.parametrize("personality", list(PERSONALITIES))
@pytest.mark.parametrize("base", [7.5, -4.0])
def test_factor_matrix(role, personality, base):
    """Every action of every role for every personality, negative rewards scaled the same way."""
    n = len(TALLIES[role])
    for a in range(n):
        pers = {r: [[personality if r == role else "none", "none"]] for r in ROLES}
        t = PersonalityReward(pers, robots_per_team=1)
        actions = {
            r: torch.tensor([[[a], [a]]]) if r == role else torch.zeros(1, 2, 1, dtype=torch.int64) for r in ROLES
        }
        rewards = {r: torch.full((1, 2, 1, 1), base, dtype=torch.float64) for r in ROLES}
        out = t(offline_td(actions, rewards))
        got = out["next", role, "reward"][0, :, 0, 0]
        assert float(got[0]) == base * EXPECTED[role][personality][a]
        assert float(got[1]) == base  # team 1 has no personality
        assert float(out["next", role, "reward_base"][0, 0, 0, 0]) == base


def test_offline_forward_is_idempotent_and_none_is_identity():
    pers = {r: [["FN", "none"]] for r in ROLES}
    t = PersonalityReward(pers, robots_per_team=1)
    actions = {r: torch.zeros(1, 2, 1, dtype=torch.int64) for r in ROLES}
    rewards = {r: torch.full((1, 2, 1, 1), 0.3, dtype=torch.float64) for r in ROLES}
    once = t(offline_td(actions, rewards)).clone()
    twice = t(once.clone())
    assert torch.equal(once["next", "commander", "reward"], twice["next", "commander", "reward"])
    ident = PersonalityReward({r: [["none", "none"]] for r in ROLES}, robots_per_team=1)
    out = ident(offline_td(actions, rewards))
    for r in ROLES:
        assert torch.equal(out["next", r, "reward"], rewards[r])


def test_personalities_per_battle():
    """One batch can hold different cases: battle 0 FN, battle 1 TS (commander action 0)."""
    t = PersonalityReward(
        {"commander": [["FN", "none"], ["TS", "none"]], "driver": [["none"] * 2] * 2, "gunner": [["none"] * 2] * 2}
    )
    f = t.factor("commander", torch.zeros(2, 2, 5, dtype=torch.int64))
    assert f[0, 0].tolist() == [3.0] * 5 and f[1, 0].tolist() == [1.0] * 5 and f[:, 1].eq(1).all()


def test_inside_transformed_env():
    b = 3
    pers = {"commander": [["FN", "none"]] * b, "driver": [["TN", "none"]] * b, "gunner": [["FS", "none"]] * b}
    env = TransformedEnv(
        BattleEnv(num_battles=b, opponent="learning", seed=4, backend="torch"), PersonalityReward(pers)
    )
    check_env_specs(env)
    assert ("commander", "reward_base") in env.reward_keys
    torch.manual_seed(0)
    data = env.rollout(300, break_when_any_done=False)
    for role in ROLES:
        nxt = data["next", role]
        action = nxt["running_action"]
        factor = torch.tensor(EXPECTED[role][pers[role][0][0]], dtype=torch.float64)[action]
        factor[:, :, 1] = 1.0  # team 1: none
        assert torch.equal(nxt["reward"], nxt["reward_base"] * factor[..., None])
    assert data["next", "gunner", "reward_base"].abs().sum() > 0, "some actions completed with a reward"


def test_unknown_personality_is_a_clear_error():
    with pytest.raises(ValueError, match=r"commander\[0\]\[0\] must be a personality \(none, TS, TN, FS, FN\)"):
        PersonalityReward({"commander": [["XY", "none"]], "driver": [["none", "none"]], "gunner": [["none", "none"]]})


@pytest.mark.parametrize(
    ("adjustment", "gain", "loss"),
    [("scale", 7.5 * 3, -4.0 * 3), ("gains", 7.5 * 3, -4.0), ("bonus", 7.5 * 3, -4.0 * (2 - 3))],
)
def test_reward_adjustments_of_negative_rewards(adjustment, gain, loss):
    """``learner.reward_adjustment``: the factor of a negative base reward (commander FN, action 0:
    factor 3); positive rewards are scaled by Eq. 3 in every variant."""
    t = PersonalityReward({r: [["FN", "none"]] for r in ROLES}, adjustment=adjustment, robots_per_team=1)
    actions = {r: torch.zeros(1, 2, 1, dtype=torch.int64) for r in ROLES}
    for base, expected in ((7.5, gain), (-4.0, loss), (0.0, 0.0)):
        rewards = {r: torch.full((1, 2, 1, 1), base, dtype=torch.float64) for r in ROLES}
        got = t(offline_td(actions, rewards))["next", "commander", "reward"][0, :, 0, 0]
        assert got.tolist() == [expected, base]  # team 1 (none) is never changed


def test_unknown_reward_adjustment_is_a_clear_error():
    with pytest.raises(ValueError, match=r"adjustment must be one of \['scale', 'gains', 'bonus'\], got 'half'"):
        PersonalityReward({r: [["FN", "none"]] for r in ROLES}, adjustment="half")


def test_a_transform_pickled_before_reward_adjustment_loads_as_the_paper():
    """Checkpoints written before ``reward_adjustment`` existed hold transforms without it."""
    import pickle

    t = PersonalityReward({r: [["FN", "none"]] for r in ROLES}, adjustment="gains")
    state = t.__getstate__()
    state.pop("adjustment")
    for r in ROLES:
        state["_buffers"].pop(f"loss_factor_{r}")
    old = PersonalityReward.__new__(PersonalityReward)
    old.__setstate__(state)
    loaded = pickle.loads(pickle.dumps(old))
    assert loaded.adjustment == "scale" and "loss_factor_commander" not in loaded.state_dict()
    for r in ROLES:
        assert torch.equal(getattr(loaded, f"loss_factor_{r}"), getattr(loaded, f"factor_{r}"))
