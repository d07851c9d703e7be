"""Team messages of the PAL robots as one int64 code per robot and turn (DESIGN §3.3, spec §12.2).

A robot broadcasts its commander's new target (low priority) and, when a bullet of at least
``Tactics.help_damage`` hit it, the shooter's id (high priority, a "cry for help"). Both fit in
the arena's message slot: ``code = (target + 1) + 256 * (attacker + 1)``, ``NO_MESSAGE`` (-1) when
there is neither. The arena delivers the code at t+1 to the sender's living teammates.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.commands import NO_MESSAGE

ID_RADIX = 256  # robot ids 0..254 fit one byte of the code
MAX_ROBOTS = ID_RADIX - 1


def encode(target: Tensor, attacker: Tensor) -> Tensor:
    """``[B, N]`` codes from target and attacker ids (-1 = not sent)."""
    code = (target + 1) + ID_RADIX * (attacker + 1)
    return torch.where((target < 0) & (attacker < 0), NO_MESSAGE, code)


def decode(code: Tensor, num_robots: int) -> tuple[Tensor, Tensor]:
    """Target and attacker ids (-1 where absent or not a robot id below ``num_robots``) of codes of any shape."""
    valid = (code >= 0) & (code < ID_RADIX * ID_RADIX)
    target = torch.where(valid, code % ID_RADIX - 1, -1)
    attacker = torch.where(valid, code // ID_RADIX - 1, -1)
    return torch.where(target < num_robots, target, -1), torch.where(attacker < num_robots, attacker, -1)
