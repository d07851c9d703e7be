"""Replay memory of the neural learners: one ring per agent group inside one TorchRL buffer.

A replication learns only from its own experience (``paltorch.pal.networks``), so a role's
``TensorDictReplayBuffer`` holds ``G`` rings of ``capacity`` transitions each, one per network,
in one ``LazyTensorStorage`` of ``G * capacity`` rows (group ``g`` owns rows
``g * capacity .. (g + 1) * capacity - 1``). TorchRL's buffer, storage and minibatch API are
used as they are; only the two policies that know about groups are paltorch's:

- ``GroupRingWriter`` writes each transition (with its ``"group"`` entry) into its group's ring,
  the oldest overwritten first;
- ``GroupSampler`` draws the same number of transitions from every group, uniformly from what that
  group holds, with the battles' own random streams (``paltorch.arena.rng``, purpose ``REPLAY``):
  a battle's minibatches do not depend on the rest of the batch.

The writer's counts and the sampler's call counter are tensors, so checkpoints hold them
(``paltorch.state``) and a resumed run draws the same minibatches.
"""

from __future__ import annotations

import logging
from typing import Any

import torch
from tensordict import TensorDictBase
from torch import Tensor
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import Sampler
from torchrl.data.replay_buffers.writers import Writer

from paltorch.arena import rng


class GroupRingWriter(Writer):
    """Writes transitions into per-group rings of ``capacity`` rows (``data["group"]`` ``[M]`` int64)."""

    def __init__(self, groups: int, capacity: int) -> None:
        super().__init__()
        self.groups, self.capacity = int(groups), int(capacity)
        self.counts = torch.zeros(self.groups, dtype=torch.int64)  # [G] transitions ever written per group

    def add(self, data: Any) -> int:
        return int(self.extend(data[None])[0])

    def extend(self, data: TensorDictBase) -> Tensor:
        group = data.get("group").to(self.counts.device)  # [M], on the CPU with the counts
        m = group.shape[0]
        if m == 0:
            return group
        order = torch.argsort(group, stable=True)  # transitions of one group keep their order
        sorted_group = group[order]
        per_group = torch.bincount(group, minlength=self.groups)  # [G]
        first = torch.cumsum(per_group, 0) - per_group  # [G] first sorted position of each group
        rank = torch.empty_like(group)
        rank[order] = torch.arange(m) - first[sorted_group]  # [M] position within its group in this call
        slot = (self.counts[group] + rank) % self.capacity
        index = group * self.capacity + slot  # [M]
        self._storage.set(index, data)
        self.counts += per_group
        return index

    def held(self) -> Tensor:
        """``[G]`` transitions each group's ring holds now."""
        return self.counts.clamp(max=self.capacity)

    def _empty(self, empty_write_count: bool = True) -> None:
        self.counts.zero_()

    def dumps(self, path):  # the run's checkpoint holds the counts (paltorch.state)
        raise NotImplementedError("paltorch checkpoints hold the writer's counts")

    def loads(self, path):
        raise NotImplementedError("paltorch checkpoints hold the writer's counts")

    def state_dict(self) -> dict[str, Any]:
        return {"counts": self.counts.clone()}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.counts.copy_(state_dict["counts"])


class GroupSampler(Sampler):
    """``K`` transitions from every group, uniform over what it holds; a sample of ``G * K`` rows,
    group-major (reshape to ``[G, K]``). A group that holds nothing gives row ``g * capacity``:
    mask it out (``DQNLearner`` weighs a group only once it holds ``warmup`` transitions).

    Args:
        writer: the buffer's ``GroupRingWriter``. seed, battle_ids: ``[B]`` the battles' streams.
        groups_per_battle: group slots of one battle (``B`` times it in all, battle-major). stream: a
            distinct number per buffer (role). rows: ``[G]`` the slots that hold a group (default
            all): a group's random numbers depend on its slot and battle only.
    """

    def __init__(self, writer: GroupRingWriter, seed: Tensor, battle_ids: Tensor, groups_per_battle: int, stream: int,
                 rows: Tensor | None = None):  # fmt: skip
        super().__init__()
        self.writer, self.seed, self.battle_ids = writer, seed, battle_ids
        self.groups_per_battle, self.stream = int(groups_per_battle), int(stream)
        self.rows = torch.arange(writer.groups) if rows is None else rows
        self.calls = torch.zeros((), dtype=torch.int64)  # minibatches drawn so far

    def sample(self, storage, batch_size: int) -> tuple[Tensor, dict]:
        g = self.writer.groups
        if batch_size % g:
            raise ValueError(f"a minibatch of {batch_size} rows does not split over {g} groups")
        k = batch_size // g
        lanes = torch.arange(self.groups_per_battle * k, dtype=torch.int64)
        counter = int(self.calls) * 8 + self.stream
        u = rng.uniform(self.seed, self.battle_ids, rng.REPLAY, counter, lanes, torch.float64)  # [B, gpb K]
        u = u.view(-1, k)[self.rows]  # [G, K]
        held = self.writer.held()  # [G]
        pick = (u * held[:, None]).to(torch.int64).clamp(max=(held - 1).clamp(min=0)[:, None])  # [G, K]
        self.calls += 1
        index = torch.arange(g)[:, None] * self.writer.capacity + pick
        return index.reshape(-1), {}

    def _sampleable_count(self, storage, batch_size: int) -> int:
        return int(self.writer.held().sum())

    def _empty(self):
        self.calls.zero_()

    def dumps(self, path):
        raise NotImplementedError("paltorch checkpoints hold the sampler's counter")

    def loads(self, path):
        raise NotImplementedError("paltorch checkpoints hold the sampler's counter")

    def state_dict(self) -> dict[str, Any]:
        return {"calls": self.calls.clone()}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.calls.copy_(state_dict["calls"])


def group_replay_buffer(
    template: TensorDictBase,
    groups: int,
    capacity: int,
    seed: Tensor,
    battle_ids: Tensor,
    groups_per_battle: int,
    stream: int,
    rows: Tensor | None = None,
    device: str | torch.device = "cpu",
) -> tuple[TensorDictReplayBuffer, GroupRingWriter, GroupSampler]:
    """A ``TensorDictReplayBuffer`` of ``groups`` rings of ``capacity`` rows on ``device``, allocated
    now from ``template`` (one transition), with its writer and sampler (``rows``:
    ``GroupSampler``'s). The writer's and sampler's indices stay on the CPU."""
    writer = GroupRingWriter(groups, capacity)
    sampler = GroupSampler(writer, seed, battle_ids, groups_per_battle, stream, rows)
    storage = LazyTensorStorage(groups * capacity, device=device)
    buffer = TensorDictReplayBuffer(storage=storage, writer=writer, sampler=sampler)
    rows = groups * capacity
    torchrl_log = logging.getLogger("torchrl")
    level = torchrl_log.level
    torchrl_log.setLevel(logging.WARNING)  # the storage announces its size at INFO, once per buffer
    try:
        storage.set(torch.arange(rows), template.expand(rows).clone().zero_())  # every row allocated and readable
    finally:
        torchrl_log.setLevel(level)
    return buffer, writer, sampler
