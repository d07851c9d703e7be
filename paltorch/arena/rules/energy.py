"""Energy changes, disabling, the inactivity rule (RobotPeer.setEnergy / zap,
Battle.resetInactiveTurnCount; spec §10, §11)."""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.constants import (
    DISABLED_ENERGY_THRESHOLD,
    INACTIVITY_ENERGY_QUANTUM,
    INACTIVITY_ZAP,
    INACTIVITY_ZAP_THRESHOLD,
)


def clamp_disabled(energy: Tensor) -> tuple[Tensor, Tensor]:
    """``RobotPeer.setEnergy``: an energy below 0.01 becomes exactly 0 (the robot is disabled).

    Returns:
        energy, zeroed (``[...]`` bool: the robot's distance and body turn remaining must be zeroed).
    """
    zeroed = energy < DISABLED_ENERGY_THRESHOLD
    return torch.where(zeroed, 0.0, energy), zeroed


def account_activity(inactivity_energy: Tensor, loss: Tensor) -> tuple[Tensor, Tensor]:
    """``Battle.resetInactiveTurnCount``: energy lost adds up; each full 10 resets the counter.

    Robocode subtracts 10 in a loop; ``e - 10 n`` is the same number in float64 (each subtraction
    is exact for ``e >= 10``), with ``n`` corrected for the rounding of ``e / 10``.

    Args:
        inactivity_energy: ``[B]`` carried remainder.
        loss: ``[B]`` energy lost this phase (>= 0).

    Returns:
        remainder ``[B]``, reset ``[B]`` bool.
    """
    e = inactivity_energy + loss
    n = torch.floor(e / INACTIVITY_ENERGY_QUANTUM)
    n = torch.where(e - INACTIVITY_ENERGY_QUANTUM * n < 0, n - 1, n)
    n = torch.where(e - INACTIVITY_ENERGY_QUANTUM * n >= INACTIVITY_ENERGY_QUANTUM, n + 1, n)
    return e - INACTIVITY_ENERGY_QUANTUM * n, n > 0


def zap(energy: Tensor, zapping: Tensor) -> tuple[Tensor, Tensor, Tensor]:
    """``RobotPeer.zap``: a robot already at 0 is killed, others lose 0.1 (below 0.1 -> 0).

    Args:
        energy: ``[B, N]``.
        zapping: ``[B, N]`` living robots of battles past the inactivity time.

    Returns:
        energy, killed ``[B, N]``, zeroed ``[B, N]`` (remaining distance and body turn to zero).
    """
    killed = zapping & (energy == 0)
    hit = zapping & ~killed
    drained = energy - INACTIVITY_ZAP
    zeroed = hit & (drained < INACTIVITY_ZAP_THRESHOLD)
    energy = torch.where(hit, torch.where(zeroed, 0.0, drained), energy)
    return energy, killed, zeroed
