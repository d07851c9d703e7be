"""Flat indexing equals advanced indexing with one index tensor per dim."""

from __future__ import annotations

import torch

from paltorch.arena import flat


def test_take_put_rows_equal_advanced_indexing():
    g = torch.Generator().manual_seed(0)
    values = torch.randn(7, 5, 4, generator=g, dtype=torch.float64)
    mask = torch.rand(7, 5, 4, generator=g) < 0.3
    b, i, j = mask.nonzero(as_tuple=True)
    p = flat.nonzero(mask)
    assert torch.equal(flat.take(values, p), values[b, i, j])
    assert torch.equal(flat.rows(p, 4), b * 5 + i)
    expected = values.clone()
    expected[b, i, j] = -1.0
    assert torch.equal(flat.put(values, p, torch.full_like(p, -1, dtype=torch.float64)), expected)
    assert not (values == -1.0).any(), "put returns a copy"
    empty = flat.nonzero(torch.zeros_like(mask))
    assert empty.numel() == 0 and torch.equal(flat.put(values, empty, flat.take(values, empty)), values)
