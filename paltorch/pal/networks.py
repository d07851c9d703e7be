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
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = torch.baddbmm(b, x, w)  # [G, K, out]
            if i < last:
                x = torch.relu(x)
        return x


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
