"""Transcendentals give the same bits for an element wherever it lies in the tensor (DESIGN §7)."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import mathfn


@pytest.fixture
def angles() -> torch.Tensor:
    g = torch.Generator().manual_seed(3)
    return (torch.rand(70_000, generator=g, dtype=torch.float64) - 0.5) * 20.0


@pytest.mark.parametrize("fn", [mathfn.atan2, mathfn.hypot], ids=lambda f: f.__name__)
def test_values_do_not_depend_on_length_or_offset(fn, angles):
    """Plain torch.atan2 / torch.hypot fail this (lengths 7-11 and 42-46 differ in the last bit)."""
    y = angles.flip(0)
    full = fn(angles, y)
    for n in range(1, 120):
        assert torch.equal(fn(angles[:n], y[:n]), full[:n]), n
        assert torch.equal(fn(angles[n : n + 50], y[n : n + 50]), full[n : n + 50]), n


@pytest.mark.parametrize("threads", [1, 2])
def test_values_do_not_depend_on_thread_chunks(threads, angles):
    old = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        y = angles.flip(0)
        ref = mathfn.hypot(angles[:40], y[:40])
        for n in (32_767, 32_769, 65_537, 70_000):  # above the grain size: several chunks
            assert torch.equal(mathfn.hypot(angles[:n], y[:n])[:40], ref), n
            assert torch.equal(mathfn.atan2(angles[:n], y[:n])[-40:], mathfn.atan2(angles[n - 40 : n], y[n - 40 : n]))
    finally:
        torch.set_num_threads(old)


def test_binary_functions_broadcast_and_keep_shape(angles):
    x = angles[:12].view(3, 4)
    y = angles[12:16]
    assert mathfn.atan2(x, y).shape == (3, 4)
    assert torch.allclose(mathfn.atan2(x, y), torch.atan2(x, y), rtol=0, atol=1e-15)
    assert torch.allclose(mathfn.hypot(x, y), torch.hypot(x, y), rtol=1e-15, atol=0)
    empty = torch.zeros(0, 5, dtype=torch.float64)
    assert mathfn.atan2(empty, empty).shape == (0, 5)
