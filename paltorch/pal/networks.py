"""Networks of the neural learners: one small MLP per agent group, all groups evaluated together.

Every replication (battle) learns on its own, as its Q-tables do in the tabular learner, so that
the replications of a case stay independent samples and their standard errors mean what they
say. A role's networks are therefore an ensemble of ``G`` MLPs with their own weights, one per
group of agents: ``share="team"`` gives the robots of a team in a battle one network
(``G = B T``), ``share="robot"`` one per robot (``G = B T R``). ``GroupedMLP`` evaluates all of
them with one batched matrix product per layer (``torch.baddbmm``), input ``[G, K, in]``.

Initial weights are PyTorch's ``nn.Linear`` default (uniform in ``+-1/sqrt(fan_in)``) drawn from
the battles' own random streams (``paltorch.arena.rng``, purpose ``NETWORK_INIT``), so a battle's
networks do not depend on the rest of the batch and the global RNG is never touched.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import Tensor, nn

from paltorch.arena import rng
from paltorch.robots.features import num_features
from paltorch.robots.perception import NUM_STATES

SHARES = ("team", "robot")  # learner.share: one network per team of a battle, or per robot
_INIT_CHUNK = 1 << 22  # random numbers drawn per call at initialisation (bounds its memory)


def groups_per_battle(share: str, teams: int, robots_per_team: int) -> int:
    """Networks of one role in one battle: ``T`` (``share="team"``) or ``T R`` (``"robot"``)."""
    if share not in SHARES:
        raise ValueError(f"learner.share must be one of {list(SHARES)}, got {share!r}")
    return teams if share == "team" else teams * robots_per_team


def _uniform_weights(seed: Tensor, battle_ids: Tensor, counter: int, per_battle: Sequence[int], bound: float) -> Tensor:
    """``[B * per_battle[0], *per_battle[1:]]`` uniform in ``[-bound, bound)`` from each battle's stream."""
    size = math.prod(per_battle)
    rows = max(1, _INIT_CHUNK // size)
    parts = []
    for lo in range(0, seed.shape[0], rows):  # initialisation only: chunks bound the hash's memory
        hi = min(seed.shape[0], lo + rows)
        lanes = torch.arange(size, dtype=torch.int64)
        u = rng.uniform(seed[lo:hi], battle_ids[lo:hi], rng.NETWORK_INIT, counter, lanes, torch.float64)  # [b, size]
        parts.append(u)
    u = torch.cat(parts).reshape(-1, *per_battle[1:])
    return ((2.0 * u - 1.0) * bound).to(torch.float32)


class GroupedMLP(nn.Module):
    """``G`` MLPs with ReLU between layers: ``[G, K, in] -> [G, K, out]``.

    Args:
        groups_per_battle: network slots per battle (``groups_per_battle``), ``B`` times it in all,
            battle-major. sizes: ``[in, hidden..., out]`` layer widths.
        seed: ``[B]`` int64 stream seeds. battle_ids: ``[B]`` int64 battle ids. stream: a distinct
            number per network family (role), so that roles draw different weights.
        rows: ``[G]`` the slots that hold a network (a team that learns), default all. A
            network's weights depend on its slot and battle only.
    """

    def __init__(self, groups_per_battle: int, sizes: Sequence[int], seed: Tensor, battle_ids: Tensor, stream: int,
                 rows: Tensor | None = None):  # fmt: skip
        super().__init__()
        self.sizes = tuple(int(s) for s in sizes)
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for layer, (fan_in, fan_out) in enumerate(zip(self.sizes[:-1], self.sizes[1:], strict=True)):
            bound = 1.0 / math.sqrt(fan_in)
            counter = (stream * 64 + layer) * 2
            w = _uniform_weights(
                seed, battle_ids, counter, (groups_per_battle, fan_in, fan_out), bound
            )  # [B gpb, in, out]
            b = _uniform_weights(
                seed, battle_ids, counter + 1, (groups_per_battle, 1, fan_out), bound
            )  # [B gpb, 1, out]
            if rows is not None:
                w, b = w[rows], b[rows]  # [G, in, out], [G, 1, out]
            self.weights.append(nn.Parameter(w))
            self.biases.append(nn.Parameter(b))

    @property
    def groups(self) -> int:
        return self.weights[0].shape[0]

    def forward(self, x: Tensor) -> Tensor:
        """``[G, ..., in] -> [G, ..., out]`` (the middle dims are the network's rows)."""
        middle = x.shape[1:-1]
        x = x.reshape(x.shape[0], -1, x.shape[-1])  # [G, K, in]
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = torch.baddbmm(b, x, w)  # [G, K, out]
            if i < last:
                x = torch.relu(x)
        return x.reshape(x.shape[0], *middle, x.shape[-1])


class GroupLayout(nn.Module):
    """Which agents each network serves: the ``G`` networks of a role, battle-major.

    Only teams that learn have networks: team 0 of every battle, and team 1 where the opponent is
    a learning PAL team (``learning``). ``share="team"``: one network per learning team of a
    battle, its ``K = R`` robots its rows; ``"robot"``: one per robot (``K = 1``).

    Args:
        num_battles: B. teams: T. robots_per_team: R. share: ``team`` or ``robot``.
        learning: ``[B, T]`` bool, the teams that learn (default: all).
    """

    def __init__(self, num_battles: int, teams: int, robots_per_team: int, share: str,
                 learning: Tensor | None = None) -> None:  # fmt: skip
        super().__init__()
        b, t, r = int(num_battles), int(teams), int(robots_per_team)
        self.num_battles, self.teams, self.robots_per_team, self.share = b, t, r, share
        self.groups_per_battle = groups_per_battle(share, t, r)  # network slots per battle
        self.per_group = r if share == "team" else 1  # K: agents of one network (its robots)
        learning = (
            torch.ones(b, t, dtype=torch.bool) if learning is None else torch.as_tensor(learning, dtype=torch.bool)
        )
        slot_learns = learning.reshape(-1).repeat_interleave(self.groups_per_battle // t)  # [B gpb]
        self.register_buffer("rows", slot_learns.nonzero()[:, 0])  # [G] the slot of each network
        agent_group = torch.full((b * self.groups_per_battle,), -1, dtype=torch.int64)
        agent_group[self.rows] = torch.arange(self.rows.numel())
        self.register_buffer("agent_group", agent_group.repeat_interleave(self.per_group))  # [B T R] network, -1

    @property
    def groups(self) -> int:
        """G, networks per role."""
        return self.rows.numel()

    @property
    def device(self) -> torch.device:
        """Where the networks are (``learner.device``); the layout's indices stay on the CPU with the engine."""
        return next(self.parameters()).device

    def networks_to(self, device: str | torch.device) -> GroupLayout:
        """Moves the networks (every submodule) to ``device``, after they were initialised on the CPU
        (the same weights on every device); the layout's index buffers stay where the env is."""
        for module in self.children():
            module.to(device)
        return self

    @property
    def group_battle(self) -> Tensor:
        """``[G]`` the battle of each network."""
        return self.rows // self.groups_per_battle

    def grouped(self, x: Tensor) -> Tensor:
        """``[B, T, R, ...] -> [G, K, ...]`` the agents of each network."""
        return x.reshape(self.num_battles * self.groups_per_battle, self.per_group, *x.shape[3:])[self.rows]

    def ungrouped(self, y: Tensor) -> Tensor:
        """``[G, K, ...] -> [B, T, R, ...]`` on the layout's (the env's) device, zeros for the agents of
        teams that do not learn."""
        y = y.to(self.rows.device)
        out = y.new_zeros(self.num_battles * self.groups_per_battle, self.per_group, *y.shape[2:])
        out[self.rows] = y
        return out.reshape(self.num_battles, self.teams, self.robots_per_team, *y.shape[2:])

    def group_of(self, agent: Tensor) -> Tensor:
        """``[M]`` flat ``[B, T, R]`` agent indices -> ``[M]`` their networks (-1: a team that does not learn)."""
        return self.agent_group[agent]


class ObservationInput(nn.Module):
    """A role's observation as the networks' input: ``table2`` -> one-hot ``[..., 72]`` float32;
    ``features`` -> the feature vector as it is."""

    def __init__(self, observation: str):
        super().__init__()
        self.observation = observation

    def forward(self, obs: Tensor) -> Tensor:
        if self.observation == "table2":
            return nn.functional.one_hot(obs, NUM_STATES).to(torch.float32)
        return obs


def observation_key(observation: str) -> str:
    """The group key the networks read: ``observation`` (the Table 2 index) or ``features``."""
    return "observation" if observation == "table2" else "features"


def role_network(observation: str, robots_per_team: int, hidden: Sequence[int], outputs: int, layout: GroupLayout,
                 seed: int, battle_ids: Tensor, stream: int) -> nn.Sequential:  # fmt: skip
    """``observation -> [G, ..., outputs]``: the input encoding then one ``GroupedMLP`` per network of ``layout``."""
    width = NUM_STATES if observation == "table2" else num_features(robots_per_team)
    seeds = torch.full((layout.num_battles,), int(seed), dtype=torch.int64)
    ids = torch.as_tensor(battle_ids, dtype=torch.int64)
    net = GroupedMLP(layout.groups_per_battle, [width, *hidden, outputs], seeds, ids, stream=stream, rows=layout.rows)
    return nn.Sequential(ObservationInput(observation), net)
