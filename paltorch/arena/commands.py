"""Per-turn robot commands with AdvancedRobot setter semantics (spec §3).

A robot program fills ``Commands`` at robot time t; the engine executes them in turn t+1 (spec
§3.3). Every setter has a ``set_*`` mask: where it is False the robot's previous value is kept,
so a program sets only what it changes, as with ``setAhead`` / ``setTurnRight`` / ...; a set value
*replaces* the remaining amount. Angles are radians, clockwise positive; ``+-inf`` is allowed for
distances and turns (move or turn forever).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch
from torch import Tensor

NO_MESSAGE = -1  # message code meaning "nothing sent"


@dataclass
class Commands:
    """What each robot sets before ``execute()``; every field ``[B, N]``."""

    distance: Tensor  # [B, N] float: setAhead(d) (> 0) / setBack(d) (< 0), px
    set_distance: Tensor  # [B, N] bool
    body_turn: Tensor  # [B, N] float: setTurnRightRadians (clockwise +), rad
    set_body_turn: Tensor  # [B, N] bool
    gun_turn: Tensor  # [B, N] float: setTurnGunRightRadians, rad
    set_gun_turn: Tensor  # [B, N] bool
    radar_turn: Tensor  # [B, N] float: setTurnRadarRightRadians, rad
    set_radar_turn: Tensor  # [B, N] bool
    max_velocity: Tensor  # [B, N] float: setMaxVelocity, becomes min(|v|, 8)
    set_max_velocity: Tensor  # [B, N] bool
    max_turn_rate: Tensor  # [B, N] float: setMaxTurnRateRadians, becomes min(|r|, 10 deg)
    set_max_turn_rate: Tensor  # [B, N] bool
    fire_power: Tensor  # [B, N] float: setFire(p); must be finite where fire is set
    fire: Tensor  # [B, N] bool
    adjust_gun_for_body: Tensor  # [B, N] bool: setAdjustGunForRobotTurn
    set_adjust_gun_for_body: Tensor  # [B, N] bool
    adjust_radar_for_gun: Tensor  # [B, N] bool: setAdjustRadarForGunTurn (engine flag only)
    set_adjust_radar_for_gun: Tensor  # [B, N] bool
    adjust_radar_for_body: Tensor  # [B, N] bool: setAdjustRadarForRobotTurn
    set_adjust_radar_for_body: Tensor  # [B, N] bool
    scan: Tensor  # [B, N] bool: scan() this turn even without moving (spec §9.1)
    message: Tensor  # [B, N] int64: broadcast code to teammates, NO_MESSAGE for none (spec §12.2)

    @classmethod
    def idle(cls, num_battles: int, num_robots: int, dtype: torch.dtype = torch.float64, device=None) -> Commands:
        """Commands that change nothing: every robot keeps what it had."""
        shape = (num_battles, num_robots)
        zeros = torch.zeros(shape, dtype=dtype, device=device)
        false = torch.zeros(shape, dtype=torch.bool, device=device)
        values = {}
        for f in fields(cls):
            if f.name == "message":
                values[f.name] = torch.full(shape, NO_MESSAGE, dtype=torch.int64, device=device)
            elif f.name.startswith(("set_", "adjust_")) or f.name in ("fire", "scan"):
                values[f.name] = false.clone()
            else:
                values[f.name] = zeros.clone()
        return cls(**values)

    @classmethod
    def where(cls, mask: Tensor, a: Commands, b: Commands) -> Commands:
        """Per robot, the commands of ``a`` where ``mask [B, N]`` is True, else those of ``b``."""
        return cls(**{f.name: torch.where(mask, getattr(a, f.name), getattr(b, f.name)) for f in fields(cls)})

    def validate(self) -> None:
        """Raises ``ValueError`` for a fire power that is not finite (it would put NaN in the state)."""
        if not bool(torch.isfinite(self.fire_power).logical_or(~self.fire).all()):
            raise ValueError(
                "Commands.fire_power must be finite where Commands.fire is set (allowed: any finite power)"
            )
