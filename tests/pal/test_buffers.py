"""``paltorch.pal.buffers``: one ring per network inside one TorchRL replay buffer."""

from __future__ import annotations

import torch
from tensordict import TensorDict

from paltorch.pal.buffers import group_replay_buffer


def _buffer(groups=4, capacity=3, battles=2):
    template = TensorDict({"x": torch.zeros(2), "group": torch.zeros((), dtype=torch.int64)}, [])
    seed = torch.full((battles,), 7, dtype=torch.int64)
    return group_replay_buffer(template, groups, capacity, seed, torch.arange(battles), groups // battles, stream=0)


def _rows(x: list[float], group: list[int]) -> TensorDict:
    values = torch.tensor(x, dtype=torch.float32)[:, None].expand(-1, 2)
    return TensorDict({"x": values, "group": torch.tensor(group)}, [len(x)])


def test_each_group_fills_its_own_ring_oldest_first():
    buf, writer, _ = _buffer()
    buf.extend(_rows([1, 2, 3, 4, 5], [0, 1, 0, 3, 0]))
    buf.extend(_rows([6, 7], [0, 0]))  # group 0 wraps: its two oldest (1 and 3) are overwritten
    x = buf.storage._storage["x"][:, 0].view(4, 3)  # [G, capacity]
    assert x[0].tolist() == [6.0, 7.0, 5.0]  # slots: 1 -> 0, 3 -> 1, 5 -> 2, then 6 -> 0, 7 -> 1
    assert x[1, 0] == 2.0 and x[3, 0] == 4.0 and writer.counts.tolist() == [5, 1, 0, 1]
    assert writer.held().tolist() == [3, 1, 0, 1]


def test_minibatches_come_from_each_groups_own_rows_and_repeat_with_the_counter():
    buf, writer, sampler = _buffer()
    buf.extend(_rows([1, 2, 3, 4, 5, 6], [0, 1, 1, 3, 0, 3]))
    first = buf.sample(4 * 50).reshape(4, 50)
    held = {0: {1.0, 5.0}, 1: {2.0, 3.0}, 3: {4.0, 6.0}}
    for g, values in held.items():
        assert set(first["x"][g, :, 0].tolist()) == values  # uniform over the group's own transitions
    assert sampler.calls == 1
    sampler.load_state_dict({"calls": torch.tensor(0)})
    again = buf.sample(4 * 50).reshape(4, 50)
    assert torch.equal(again["x"], first["x"])  # the same counter draws the same rows (resume)


def test_a_battles_minibatch_does_not_depend_on_the_other_battles():
    """Battle 1 alone (its two groups) draws the rows it draws as the second battle of a batch of two."""
    pair, _, _ = _buffer(groups=4, battles=2)
    pair.extend(_rows([1, 2, 3, 4, 5, 6], [0, 2, 3, 2, 0, 3]))
    template = TensorDict({"x": torch.zeros(2), "group": torch.zeros((), dtype=torch.int64)}, [])
    alone, _, _ = group_replay_buffer(template, 2, 3, torch.full((1,), 7), torch.tensor([1]), 2, stream=0)
    alone.extend(_rows([2, 3, 4, 6], [0, 1, 0, 1]))
    a = pair.sample(4 * 20).reshape(4, 20)["x"][2:]
    b = alone.sample(2 * 20).reshape(2, 20)["x"]
    assert torch.equal(a, b)
