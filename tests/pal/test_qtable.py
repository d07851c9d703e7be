"""Tabular Q: hand-computed updates per role, loss + SGD = in-place, the policy's greed, ties and
held actions, and learning a known best action."""

from __future__ import annotations

import copy

import pytest
import torch
from tensordict import TensorDict

from paltorch.pal.loss import TabularQLoss
from paltorch.pal.personality import ROLES
from paltorch.pal.qtable import NUM_ACTIONS, EpsilonGreedyPolicy, QTables, TabularQLearner


@pytest.mark.parametrize("role", ROLES)
def test_one_hand_computed_update(role):
    tables = QTables(1, 2, 5)
    q = tables.tables[role]
    with torch.no_grad():
        q[0, 0, 2, 10, 1] = 2.0  # Q(s, a)
        q[0, 0, 2, 20, :] = torch.arange(NUM_ACTIONS[role], dtype=torch.float64)  # max Q(s') = A - 1
    learner = TabularQLearner(tables, alpha=0.1, gamma=0.9)
    s = torch.zeros(1, 2, 5, dtype=torch.int64)
    s[0, 0, 2] = 10
    a = torch.zeros_like(s)
    a[0, 0, 2] = 1
    s_next = torch.zeros_like(s)
    s_next[0, 0, 2] = 20
    done = torch.zeros(1, 2, 5, dtype=torch.bool)
    done[0, 0, 2] = True
    r = torch.full((1, 2, 5), 5.0, dtype=torch.float64)
    learner.apply(role, s, a, r, s_next, torch.zeros_like(done), done)
    expected = 2.0 + 0.1 * (5.0 + 0.9 * (NUM_ACTIONS[role] - 1) - 2.0)
    assert float(q.detach()[0, 0, 2, 10, 1]) == expected
    assert int((q != 0).sum()) == 1 + NUM_ACTIONS[role] - 1  # nothing else moved (the s' row had A - 1 nonzeros)
    # terminal: no bootstrap
    learner.apply(role, s, a, r, s_next, done, done)
    assert float(q.detach()[0, 0, 2, 10, 1]) == expected + 0.1 * (5.0 - expected)


def _transition_td(b=2, seed=0):
    g = torch.Generator().manual_seed(seed)
    shape = (b, 2, 5)
    groups, nxt = {}, {}
    for role in ROLES:
        n = NUM_ACTIONS[role]
        groups[role] = TensorDict(
            {"state": torch.randint(72, shape, generator=g), "action": torch.randint(n, shape, generator=g)},
            batch_size=shape,
        )
        nxt[role] = TensorDict(
            {
                "reward": torch.randn(*shape, 1, generator=g, dtype=torch.float64) * 10,
                "observation": torch.randint(72, shape, generator=g),
                "terminal": torch.rand(shape, generator=g) < 0.2,
                "completed": torch.rand(shape, generator=g) < 0.6,
            },
            batch_size=shape,
        )
    return TensorDict({**groups, "next": TensorDict(nxt, batch_size=[b])}, batch_size=[b])


def test_loss_and_one_sgd_step_equal_the_in_place_update():
    tables = QTables(2, 2, 5)
    with torch.no_grad():
        for q in tables.tables.values():
            q.copy_(torch.randn(q.shape, generator=torch.Generator().manual_seed(1), dtype=torch.float64))
    other = copy.deepcopy(tables)
    td = _transition_td()
    learner = TabularQLearner(tables, alpha=0.1, gamma=0.9)
    for role in ROLES:
        g, n = td[role], td["next", role]
        learner.apply(
            role, g["state"], g["action"], n["reward"][..., 0], n["observation"], n["terminal"], n["completed"]
        )
    loss = TabularQLoss(other, gamma=0.9)
    opt = torch.optim.SGD(other.parameters(), lr=0.1)
    losses = loss(td)
    assert set(losses.keys()) == {f"loss_{r}" for r in ROLES}
    sum(losses.values()).backward()
    opt.step()
    for role in ROLES:
        torch.testing.assert_close(other.tables[role].detach(), tables.tables[role].detach(), rtol=0, atol=1e-12)


def _policy_td(b, role_mask=True, held=None):
    shape = (b, 2, 5)
    groups = {}
    for role in ROLES:
        g = {"observation": torch.zeros(shape, dtype=torch.int64), "mask": torch.full(shape, role_mask)}
        if held is not None:
            g["running_action"] = torch.full(shape, held)
        groups[role] = TensorDict(g, batch_size=shape)
    return TensorDict(groups, batch_size=[b])


def test_greedy_with_uniform_random_ties():
    """epsilon = 0 on a zero table: every action about equally often (not always action 0)."""
    tables = QTables(50, 2, 5)
    policy = EpsilonGreedyPolicy(tables, epsilon=0.0)
    counts = {r: torch.zeros(NUM_ACTIONS[r]) for r in ROLES}
    for _ in range(20):
        td = policy(_policy_td(50))
        for r in ROLES:
            counts[r] += torch.bincount(td[r, "action"].flatten(), minlength=NUM_ACTIONS[r])
    for r in ROLES:
        share = counts[r] / counts[r].sum()
        assert (share - 1.0 / NUM_ACTIONS[r]).abs().max() < 0.03, (r, share)
    with torch.no_grad():
        tables.tables["driver"][:, :, :, 0, 3] = 1.0
    td = policy(_policy_td(50))
    assert (td["driver", "action"] == 3).all(), "a unique best action is always taken at epsilon 0"


def test_epsilon_explores_at_the_set_rate():
    tables = QTables(100, 2, 5)
    with torch.no_grad():
        tables.tables["gunner"][..., 0, 2] = 1.0
    policy = EpsilonGreedyPolicy(tables, epsilon=0.2)
    other = sum(int((policy(_policy_td(100))["gunner", "action"] != 2).sum()) for _ in range(10))
    assert abs(other / (100 * 10 * 10) - 0.2 * 3 / 4) < 0.02


def test_busy_agents_keep_their_action():
    tables = QTables(4, 2, 5)
    policy = EpsilonGreedyPolicy(tables, epsilon=1.0)
    td = policy(_policy_td(4, role_mask=False, held=1))
    for r in ROLES:
        assert (td[r, "action"] == 1).all()


def test_policy_is_deterministic_and_battle_independent():
    def actions(b, ids):
        tables = QTables(b, 2, 5)
        policy = EpsilonGreedyPolicy(tables, epsilon=0.5, seed=3, battle_ids=torch.tensor(ids))
        return torch.stack([policy(_policy_td(b))["driver", "action"] for _ in range(5)])

    both = actions(2, [0, 1])
    assert torch.equal(both, actions(2, [0, 1]))
    assert torch.equal(both[:, 1:], actions(1, [1]))


@pytest.mark.parametrize(("key", "kwargs"), [("learner.alpha", {"alpha": 1.5}), ("learner.gamma", {"gamma": -0.1})])
def test_bad_learner_values(key, kwargs):
    with pytest.raises(ValueError, match=key):
        TabularQLearner(QTables(1), **kwargs)
    with pytest.raises(ValueError, match="learner.epsilon"):
        EpsilonGreedyPolicy(QTables(1), epsilon=2.0)


def test_a_choosing_agent_draws_the_same_whoever_else_chooses():
    """Only the choosing agents draw, each from its own lanes: masking others out changes nothing."""
    tables = QTables(3, 2, 5)
    with torch.no_grad():
        for q in tables.tables.values():
            q.copy_(torch.randint(3, q.shape, generator=torch.Generator().manual_seed(4)).to(q.dtype))  # ties
    state = torch.randint(72, (3, 2, 5), generator=torch.Generator().manual_seed(5))

    def act(mask):
        policy = EpsilonGreedyPolicy(tables, epsilon=0.3, seed=8)
        groups = {
            r: TensorDict(
                {"observation": state, "mask": mask, "running_action": torch.full_like(state, 9)}, batch_size=[3, 2, 5]
            )
            for r in ROLES
        }
        return policy(TensorDict(groups, batch_size=[3]))

    every = act(torch.ones(3, 2, 5, dtype=torch.bool))
    some = torch.rand(3, 2, 5, generator=torch.Generator().manual_seed(6)) < 0.4
    part = act(some)
    for r in ROLES:
        assert torch.equal(part[r, "action"][some], every[r, "action"][some])
        assert (part[r, "action"][~some] == 9).all(), "the others keep their held action"
    none = act(torch.zeros(3, 2, 5, dtype=torch.bool))
    assert all((none[r, "action"] == 9).all() for r in ROLES)
