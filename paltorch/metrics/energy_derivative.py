"""The paper's energy derivative (DESIGN §3.7): how fast a robot gains or loses energy in a round.

Per robot and round: ``ED = (e_final - e_start) / turns_fought``, with ``e_final`` the energy at
the decisive turn for survivors and 0 for the dead, and ``turns_fought`` the turns until death or
until the decisive turn. A team's ED is the mean over its robots; a learning curve averages team
ED over epochs of 55 rounds and, across replications, reports the mean and the standard error.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

EPOCH_ROUNDS = 55  # paper/pal2014.yaml battle.epoch_rounds


def robot_ed(energy_final: Tensor, energy_start: Tensor, turns_fought: Tensor) -> Tensor:
    """``[..., R]`` ED of each robot (``energy_final`` already 0 for the dead)."""
    return (energy_final - energy_start) / turns_fought.clamp(min=1).to(energy_final.dtype)


def team_ed(robots) -> Tensor:
    """``[B, T]`` team ED from the env's ``("next", "robots")`` group at a round's end ``[B, T, R]``
    (``energy_final``: the energy at the decisive turn, which the optional tail does not change)."""
    final = robots.get("energy_final", None)
    final = robots.get("energy") if final is None else final
    return robot_ed(final, robots.get("energy_start"), robots.get("turns_fought")).mean(-1)


def epochs(curve: Tensor, epoch_rounds: int = EPOCH_ROUNDS) -> Tensor:
    """``[B, rounds] -> [B, rounds // epoch_rounds]`` mean over whole epochs."""
    b, n = curve.shape
    k = n // epoch_rounds
    return curve[:, : k * epoch_rounds].reshape(b, k, epoch_rounds).mean(-1)


def mean_and_standard_error(values: Tensor) -> tuple[Tensor, Tensor]:
    """Over replications (dim 0): mean and ``std(ddof=1) / sqrt(n)``."""
    n = values.shape[0]
    se = values.std(0, unbiased=True) / math.sqrt(n) if n > 1 else torch.zeros_like(values[0])
    return values.mean(0), se
