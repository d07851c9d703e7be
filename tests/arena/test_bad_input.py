"""Bad input gives a clear ValueError naming the key and the allowed values."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import Arena, ArenaConfig, Commands


@pytest.mark.parametrize("key,value", [("width", 399), ("height", 5001), ("width", 800.5)])
def test_field_size(key, value):
    with pytest.raises(ValueError, match=rf"arena.{key} must be an integer in \[400, 5000\]"):
        ArenaConfig(**{key: value})


def test_unknown_robot_kind():
    with pytest.raises(ValueError, match=r"arena.kinds\[3\] must be one of \['advanced', 'droid'\]"):
        ArenaConfig(teams=[0, 0, 1, 1], kinds=["advanced", "droid", "advanced", "sentry"])


@pytest.mark.parametrize("power", [float("nan"), float("inf")])
def test_fire_power_not_finite(power):
    arena = Arena(ArenaConfig(num_battles=2))
    state = arena.reset()
    c = Commands.idle(2, 10)
    c.fire[1, 3] = True
    c.fire_power[1, 3] = power
    with pytest.raises(ValueError, match="fire_power must be finite"):
        arena.step(state, c)
    assert torch.isfinite(state.energy).all()


def test_other_keys():
    with pytest.raises(ValueError, match="arena.dtype must be one of"):
        ArenaConfig(dtype="float16")
    with pytest.raises(ValueError, match="arena.gun_cooling_rate must be > 0"):
        ArenaConfig(gun_cooling_rate=0)


def test_engine_and_device_are_checked(monkeypatch):
    """One line naming the key: an unknown backend, a device torch lacks, numba off the CPU or in float32."""
    from paltorch.arena.config import check_engine, default_backend

    with pytest.raises(ValueError, match=r"arena.backend must be one of \['numba', 'torch', 'pymunk'\], got 'jax'"):
        ArenaConfig(backend="jax")
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match=r"arena.device='cuda' but this torch has no CUDA"):
            ArenaConfig(device="cuda", backend="torch")
    with pytest.raises(ValueError, match=r"arena.device must be a torch device"):
        ArenaConfig(device="gpu")
    with pytest.raises(ValueError, match=r"arena.backend=numba computes in float64 only"):
        ArenaConfig(backend="numba", dtype="float32")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    with pytest.raises(ValueError, match=r"arena.backend=numba runs on the CPU only; arena.device='cuda' needs"):
        check_engine("numba", "cuda", "float64")
    assert default_backend("cpu") == "numba" and default_backend("cuda:0") == "torch"
