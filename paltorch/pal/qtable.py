"""Tabular Q-learning (Eq. 1) as TorchRL modules: the tables, an epsilon-greedy policy, and the
in-place update of the training loop.

One table ``Q [S, A]`` per agent, i.e. ``[B, T, R, S, A]`` per role, zero-initialised. An agent
updates once per completed action: ``Q(s, a) += alpha * (r_adj + gamma * max_a' Q(s', a') - Q(s, a))``
with no bootstrap on terminal transitions (DESIGN §3.6), where ``s`` is the state in which the
action was chosen and ``s'`` the state at its completion.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import Tensor, nn

from paltorch.arena import rng
from paltorch.pal.personality import ROLES, TALLIES
from paltorch.robots.perception import NUM_STATES

NUM_ACTIONS = {role: len(TALLIES[role]) for role in ROLES}
_MAX_ACTIONS = max(NUM_ACTIONS.values())
_LANES = 2 + _MAX_ACTIONS  # per agent and call: explore coin, random action, one tie-break key per action


class QTables(nn.Module):
    """The Q-tables of every agent: ``tables[role]`` is ``[B, T, R, S, A]`` (parameters, so that
    ``TabularQLoss`` can differentiate them; the training loop updates them in place)."""

    def __init__(self, num_battles: int, teams: int = 2, robots_per_team: int = 5, dtype=torch.float64, device=None):
        super().__init__()
        shape = (num_battles, teams, robots_per_team, NUM_STATES)
        self.tables = nn.ParameterDict(
            {r: nn.Parameter(torch.zeros(*shape, NUM_ACTIONS[r], dtype=dtype, device=device)) for r in ROLES}
        )

    def values(self, role: str, state: Tensor) -> Tensor:
        """``state [B, ..., T, R] -> [B, ..., T, R, A]`` action values in each agent's own table."""
        q = self.tables[role]  # [B, T, R, S, A]
        b, t, r, s, a = q.shape
        extra = state.dim() - 3
        agent = torch.arange(b * t * r, device=state.device).view(b, *([1] * extra), t, r)  # [B, 1.., T, R]
        rows = (agent * s + state).reshape(-1)  # one row of the flat tables per agent and state
        return q.view(b * t * r * s, a).index_select(0, rows).view(*state.shape, a)

    def agent_values(self, role: str, agent: Tensor, state: Tensor) -> Tensor:
        """``[M] -> [M, A]`` action values of the agents ``agent`` (flat ``[B, T, R]`` indices) in ``state``."""
        q = self.tables[role]  # [B, T, R, S, A]
        s, a = q.shape[-2:]
        return q.view(-1, a).index_select(0, agent * s + state)


def greedy_random_ties(q: Tensor, keys: Tensor) -> Tensor:
    """``argmax`` over the last dim with ties broken by ``keys`` (uniforms of the same shape)."""
    best = q == q.amax(-1, keepdim=True)
    return torch.where(best, keys, -1.0).argmax(-1)


class EpsilonGreedyPolicy(TensorDictModuleBase):
    """Fused epsilon-greedy policy of the three roles over ``QTables``.

    Where ``(role, "mask")`` is True it picks a random action with probability ``epsilon`` and
    else the greedy one (argmax ties broken uniformly at random); elsewhere it writes the held
    ``(role, "running_action")`` (or leaves the input action), since the env ignores those anyway.
    All random numbers come from the battles' EXPLORATION streams, keyed by a per-battle call
    counter, so a battle's choices do not depend on the rest of the batch.

    Args:
        tables: the agents' Q-tables.
        epsilon: exploration rate in [0, 1].
        seed: stream seed. battle_ids: ``[B]`` battle ids (default ``0..B-1``).
    """

    def __init__(self, tables: QTables, epsilon: float = 0.1, seed: int = 0, battle_ids: Tensor | None = None):
        super().__init__()
        if not 0.0 <= float(epsilon) <= 1.0:
            raise ValueError(f"learner.epsilon must be in [0, 1], got {epsilon!r}")
        self.tables = tables
        self.in_keys = [(r, k) for r in ROLES for k in ("observation", "mask")]
        self.out_keys = [(r, "action") for r in ROLES]
        b = next(iter(tables.tables.values())).shape[0]
        device = next(iter(tables.tables.values())).device
        self.register_buffer("epsilon", torch.tensor(float(epsilon), dtype=torch.float64))
        self.register_buffer("seed", torch.full((b,), int(seed), dtype=torch.int64, device=device))
        ids = torch.arange(b, device=device) if battle_ids is None else torch.as_tensor(battle_ids).to(device)
        self.register_buffer("battle_ids", ids)
        self.register_buffer("calls", torch.zeros(b, dtype=torch.int64, device=device))  # [B] counter

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        for i, role in enumerate(ROLES):
            state = tensordict.get((role, "observation"))  # [B, T, R]
            mask = tensordict.get((role, "mask"))
            held = tensordict.get((role, "running_action"), None)
            if held is None:
                held = tensordict.get((role, "action"), None)
            action = torch.zeros_like(state) if held is None else held.clone()  # [B, T, R]
            # only the choosing agents draw: their numbers are those of their own lanes
            chooser = mask.reshape(-1).nonzero()[:, 0]  # [M] flat agent index
            t, r = state.shape[-2:]
            battle, agent_in_battle = chooser // (t * r), chooser % (t * r)  # [M]
            q = self.tables.agent_values(role, chooser, state.reshape(-1)[chooser])  # [M, A]
            n = q.shape[-1]
            lanes = (i * t * r + agent_in_battle)[:, None] * _LANES + torch.arange(2 + n, device=state.device)
            u = rng.uniform(
                self.seed, self.battle_ids, rng.EXPLORATION, self.calls, lanes, q.dtype, rows=battle
            )  # [M, 2+A]
            greedy = greedy_random_ties(q, u[..., 2:])
            random = (u[..., 1] * n).to(torch.int64).clamp(max=n - 1)
            chosen = torch.where(u[..., 0] < self.epsilon.to(q.dtype), random, greedy)  # [M]
            action.view(-1).index_copy_(0, chooser, chosen)
            tensordict.set((role, "action"), action)
        self.calls += 1
        return tensordict


class TabularQLearner(nn.Module):
    """The fast in-place Eq. 1 update used in training, plus the transitions it learns from.

    Call ``update(step_td)`` on each output of ``env.step`` (root = time t, ``"next"`` = t + 1): it
    remembers the (state, action) of every agent that chose at t, then updates every agent whose
    action completed at t + 1, exactly once.
    """

    def __init__(self, tables: QTables, alpha: float = 0.1, gamma: float = 0.9):
        super().__init__()
        for key, value in (("learner.alpha", alpha), ("learner.gamma", gamma)):
            if not 0.0 <= float(value) <= 1.0:
                raise ValueError(f"{key} must be in [0, 1], got {value!r}")
        self.tables, self.alpha, self.gamma = tables, float(alpha), float(gamma)
        for role in ROLES:
            shape = tables.tables[role].shape[:3]
            dev = tables.tables[role].device
            self.register_buffer(f"start_state_{role}", torch.zeros(shape, dtype=torch.int64, device=dev))  # [B, T, R]
            self.register_buffer(f"start_action_{role}", torch.zeros(shape, dtype=torch.int64, device=dev))

    def remember_choices(self, tensordict: TensorDictBase) -> None:
        """Stores (s, a) where ``(role, "mask")`` is True in ``tensordict`` (the data at time t)."""
        for role in ROLES:
            mask = tensordict.get((role, "mask"))
            for name, key in (("start_state", "observation"), ("start_action", "action")):
                buf = getattr(self, f"{name}_{role}")
                buf.copy_(torch.where(mask, tensordict.get((role, key)), buf))

    def transitions(self, step_td: TensorDictBase) -> TensorDict:
        """The completed transitions of one step as a TensorDict (what ``TabularQLoss`` reads):
        ``(role, "state")``, ``(role, "action")`` and ``("next", role, ...)`` reward, observation,
        terminal, completed."""
        b = step_td.batch_size
        out = {}
        nxt = {}
        for role in ROLES:
            g = step_td.get(("next", role))
            shape = g.batch_size
            out[role] = TensorDict(
                {
                    "state": getattr(self, f"start_state_{role}").clone(),
                    "action": getattr(self, f"start_action_{role}").clone(),
                },
                batch_size=shape,
            )
            nxt[role] = g.select("reward", "observation", "terminal", "completed")
        return TensorDict({**out, "next": TensorDict(nxt, batch_size=b)}, batch_size=b)

    @torch.no_grad()
    def update(self, step_td: TensorDictBase, active: Tensor | None = None) -> None:
        """Remembers the choices at t, then applies Eq. 1 in place for the actions completed at t + 1.

        ``active``: ``[B]`` bool, the battles that still learn (None: all); a battle that has played
        all its rounds keeps its tables, so that it ends as it would alone.
        """
        self.remember_choices(step_td)
        for role in ROLES:
            g = step_td.get(("next", role))
            completed = g.get("completed")  # [B, T, R]
            if active is not None:
                completed = completed & active[:, None, None]
            self.apply(role, getattr(self, f"start_state_{role}"), getattr(self, f"start_action_{role}"),
                       g.get("reward")[..., 0], g.get("observation"), g.get("terminal"), completed)  # fmt: skip

    @torch.no_grad()
    def apply(self, role: str, s: Tensor, a: Tensor, r: Tensor, s_next: Tensor, terminal: Tensor, done: Tensor) -> None:
        """``Q[s, a] += alpha (r + gamma max Q[s'] (1 - terminal) - Q[s, a])`` where ``done``; all ``[B, T, R]``."""
        q = self.tables.tables[role]  # [B, T, R, S, A]
        n_s, n_a = q.shape[-2:]
        flat = q.view(-1)
        agent = torch.arange(s.numel(), device=s.device).view(s.shape)
        index = ((agent * n_s + s) * n_a + a).reshape(-1)  # [B T R] entry of each agent's (s, a)
        q_sa = flat.index_select(0, index).view(s.shape)
        bootstrap = self.tables.values(role, s_next).amax(-1)
        target = r.to(q.dtype) + self.gamma * torch.where(terminal, 0.0, bootstrap)
        new = q_sa + self.alpha * (target - q_sa)
        flat.index_copy_(0, index, torch.where(done, new, q_sa).reshape(-1))
