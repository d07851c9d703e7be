"""Per-victim reductions of the bullet slots equal the [B, K, N] one-hot they replace."""

from __future__ import annotations

import torch

from paltorch.robots import hits


def test_last_slot_and_largest_damage_equal_the_one_hot_reduction():
    g = torch.Generator().manual_seed(1)
    b, k, n = 9, 80, 10
    victim = torch.randint(-1, n, (b, k), generator=g)  # -1: no hit
    victim[0] = -1  # a battle without hits
    damage = torch.where(victim >= 0, torch.rand(b, k, generator=g, dtype=torch.float64) * 16, 0.0)
    counts = torch.rand(b, k, generator=g) < 0.5
    one_hot = (victim[..., None] == torch.arange(n)) & (victim[..., None] >= 0)  # [B, K, N]
    slots = torch.arange(k)[:, None]
    expected_slot = torch.where(one_hot & counts[..., None], slots, -1).amax(1)
    expected_damage = torch.where(one_hot, damage[..., None], 0.0).amax(1)
    assert torch.equal(hits.last_slot(victim, counts, n), expected_slot)
    assert torch.equal(hits.largest_damage(victim, damage, n), expected_damage)
    assert (hits.last_slot(victim, counts, n)[0] == -1).all()
