"""The arena on CUDA gives the CPU's numbers to float tolerance (skipped without a GPU)."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import Arena, ArenaConfig
from scripts.bench import random_commands


@pytest.mark.gpu
@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_cuda_matches_cpu():
    results = {}
    for device in ("cpu", "cuda"):
        arena = Arena(ArenaConfig(num_battles=16, seed=4, device=device))
        state = arena.reset()
        pool = random_commands(16, 10, torch.Generator().manual_seed(4), device, torch.float64)
        for i in range(300):
            state, _ = arena.step(state, pool[i % len(pool)])
        results[device] = state
    cpu, gpu = results["cpu"], results["cuda"].to("cpu")
    assert torch.equal(cpu.alive, gpu.alive)
    for name in ("x", "y", "heading", "energy", "gun_heat"):
        assert torch.allclose(getattr(cpu, name), getattr(gpu, name), atol=1e-6), name
