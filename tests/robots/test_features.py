"""``robot_features``: what a real robot knows, nothing more, the same on both engines."""

from __future__ import annotations

import dataclasses

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from paltorch.envs import BattleEnv
from paltorch.robots.features import feature_names, num_features, robot_features
from paltorch.robots.programs import NUM_ACTIONS, ROLES

R = 5


def _played(backend: str = "torch", turns: int = 25, seed: int = 3) -> tuple[BattleEnv, dict]:
    """A features env of 4 battles after ``turns`` turns of random actions."""
    env = BattleEnv(num_battles=4, opponent=["static", "learning"] * 2, seed=seed, backend=backend,
                    observation="features", max_round_turns=200)  # fmt: skip
    g = torch.Generator().manual_seed(seed)
    td = env.reset()
    for _ in range(turns):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        _, td = env.step_and_maybe_reset(td)
    return env, td


def _features(env: BattleEnv, state=None) -> torch.Tensor:
    return robot_features(env.pal.perception, env.state if state is None else state, 800.0, 600.0)


def test_names_and_size():
    names = feature_names(R)
    assert len(names) == num_features(R) == 131 and len(set(names)) == len(names)
    assert num_features(2) == len(feature_names(2))


@pytest.mark.parametrize("backend", ["torch", "numba"])
def test_specs_pass_for_both_observations(backend):
    for observation in ("table2", "features"):
        check_env_specs(BattleEnv(num_battles=2, opponent="learning", backend=backend, observation=observation))


def test_unknown_observation_names_the_key():
    with pytest.raises(ValueError, match=r"env.observation must be one of \['table2', 'features'\], got 'pixels'"):
        BattleEnv(num_battles=1, observation="pixels")


def test_an_enemy_no_robot_of_the_team_has_scanned_changes_no_feature():
    env, td = _played(turns=1)  # after one turn the radars have found about half the enemies
    p, s = env.pal.perception, env.state
    before = _features(env)  # [B, N, F]
    assert torch.equal(before.view(4, 2, R, -1), td["gunner", "features"])
    unseen = [(b, j) for b in range(4) for j in range(R, 2 * R) if s.alive[b, j] and not p.known[b, :R, j].any()]
    seen = [(b, j) for b in range(4) for j in range(R, 2 * R) if p.known[b, :R, j].any()]
    assert unseen and seen, "the scene must hold an unscanned and a scanned enemy"
    fields = ("x", "y", "heading", "gun_heading", "radar_heading", "velocity", "energy", "gun_heat")
    for b, j in unseen:
        changed = {f: getattr(s, f).clone() for f in fields}
        for f in fields:
            changed[f][b, j] = changed[f][b, j] * 0.5 + 1.25  # another pose, speed, energy and heat
        after = _features(env, dataclasses.replace(s, **changed))
        assert torch.equal(after[:, :R], before[:, :R]), f"battle {b}: unscanned enemy {j} leaked into team 0"
    # the check has teeth: the same change of a robot's own state, or of a track it holds, shows
    b, j = seen[0]
    own = s.energy.clone()
    own[b, 0] += 7.0
    assert not torch.equal(_features(env, dataclasses.replace(s, energy=own))[b, 0], before[b, 0])
    observer = int(p.known[b, :R, j].nonzero()[0, 0])
    moved = p.x.clone()
    moved[b, observer, j] += 40.0
    env.pal.perception = dataclasses.replace(p, x=moved)
    assert not torch.equal(_features(env)[b, observer], before[b, observer])


def test_both_engines_give_the_same_features():
    """The compiled engine's perception, copied from the torch env's and stepped one turn, gives the
    torch env's features (``tests/envs/test_battle_env_compiled.py`` holds the perception equal)."""
    from tests.envs.test_battle_env_compiled import _arena_agrees, _compiled_copy

    env = BattleEnv(num_battles=4, opponent=["static", "learning"] * 2, seed=8, backend="torch",
                    observation="features", max_round_turns=120)  # fmt: skip
    g = torch.Generator().manual_seed(2)
    td = env.reset()
    compared = 0
    for _ in range(60):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        c = _compiled_copy(env)
        for i, role in enumerate(ROLES):
            c.env.actions[i] = td[role, "action"].reshape(4, 2 * R).numpy()
        out = env.step(td)
        c.step()
        mine = robot_features(c.perception, c.state, 800.0, 600.0).view(4, 2, R, -1)
        for b in range(4):
            if _arena_agrees(env, c, b):
                compared += 1
                assert torch.equal(mine[b], out["next", "driver", "features"][b])
        td = env.step_mdp(out)
        if out["next", "done"].any():
            td = env.reset(td.set("_reset", out["next", "done"]))
    assert compared >= 200
