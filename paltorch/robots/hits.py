"""This turn's bullet hits per victim: ``[B, K]`` bullet slots reduced onto ``[B, N]`` robots.

One scatter over the slots instead of a ``[B, K, N]`` one-hot (K = 80 slots for the paper's
field): the same numbers, a tenth of the work.
"""

from __future__ import annotations

import torch
from torch import Tensor


def _onto_robots(victim: Tensor, values: Tensor, fill: float | int, num_robots: int) -> Tensor:
    """``[B, N]``: the largest of ``values [B, K]`` over the slots that hit each robot, else ``fill``.

    ``values`` must be ``fill`` (or smaller) where a slot should not count; slots with victim -1
    are parked on robot 0 and hold ``fill``.
    """
    out = torch.full((victim.shape[0], num_robots), fill, dtype=values.dtype, device=values.device)  # [B, N]
    return out.scatter_reduce_(1, victim.clamp(min=0), values, "amax", include_self=True)


def last_slot(victim: Tensor, counts: Tensor, num_robots: int) -> Tensor:
    """``[B, N]`` int64: the highest bullet slot whose hit on the robot ``counts`` (``[B, K]`` bool), -1 if none.

    Args:
        victim: ``[B, K]`` int64 robot hit by each slot's bullet this turn, -1 for none.
        counts: ``[B, K]`` bool, the slots to consider (a slot with victim -1 never counts).
        num_robots: N.
    """
    slots = torch.arange(victim.shape[1], device=victim.device)  # [K]
    return _onto_robots(victim, torch.where(counts & (victim >= 0), slots, -1), -1, num_robots)


def largest_damage(victim: Tensor, damage: Tensor, num_robots: int) -> Tensor:
    """``[B, N]``: the largest bullet damage each robot took this turn (0 if not hit); damage ``[B, K]`` >= 0."""
    return _onto_robots(victim, torch.where(victim >= 0, damage, 0.0), 0.0, num_robots)
