"""The state of B battles of N robots, with bullets in fixed slots (shapes written once, here)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import torch
from torch import Tensor

from paltorch.arena.constants import (
    BULLET_SPEED_BASE,
    BULLET_SPEED_PER_POWER,
    GUN_HEAT_BASE,
    GUN_HEAT_POWER_DIVISOR,
    MAX_BULLET_POWER,
    MIN_BULLET_POWER,
)


@dataclass
class ArenaState:
    """Everything the engine carries from one turn to the next.

    Robot fields are ``[B, N]``, bullet fields ``[B, K]`` (``K = N * bullets_per_robot``; robot n
    owns slots ``n * P .. (n + 1) * P - 1``), battle fields ``[B]``. Positions in px (y up),
    angles in rad (0 = north, clockwise).
    """

    # --- robots: pose and motion ------------------------------------------------------------
    x: Tensor  # [B, N] centre x
    y: Tensor  # [B, N] centre y
    heading: Tensor  # [B, N] body heading
    gun_heading: Tensor  # [B, N] absolute gun heading
    radar_heading: Tensor  # [B, N] absolute radar heading
    velocity: Tensor  # [B, N] px/turn, signed
    energy: Tensor  # [B, N]
    gun_heat: Tensor  # [B, N]
    box_x: Tensor  # [B, N] float32-rounded lower-left corner of the box (spec §1.3, §1.4)
    box_y: Tensor  # [B, N]
    # --- robots: the engine's copy of the commands (remaining amounts, limits, flags) ---------
    distance_remaining: Tensor  # [B, N] px
    body_turn_remaining: Tensor  # [B, N] rad
    gun_turn_remaining: Tensor  # [B, N] rad
    radar_turn_remaining: Tensor  # [B, N] rad
    max_velocity: Tensor  # [B, N] px/turn, in [0, 8]
    max_turn_rate: Tensor  # [B, N] rad/turn, in [0, 10 deg]
    adjust_gun_for_body: Tensor  # [B, N] bool
    adjust_radar_for_gun: Tensor  # [B, N] bool
    adjust_radar_for_body: Tensor  # [B, N] bool
    over_driving: Tensor  # [B, N] bool, RobotPeer.isOverDriving (carried across rounds)
    in_collision: Tensor  # [B, N] bool, at fault in a ram last turn: no body turn now (spec §5.4)
    alive: Tensor  # [B, N] bool
    robot_state: Tensor  # [B, N] int64, STATE_* of the last turn (spec §10.4)
    # --- robots: fixed for the battle ---------------------------------------------------------
    present: Tensor  # [B, N] bool, the slot holds a robot (batches may mix battle sizes)
    team: Tensor  # [B, N] int64 team id in [0, N); a robot without team has its own id
    is_leader: Tensor  # [B, N] bool, first member of a real team (spec §12.1)
    is_droid: Tensor  # [B, N] bool, robocode.Droid: +20 energy, never scans
    # --- bullets ----------------------------------------------------------------------------
    bullet_active: Tensor  # [B, K] bool, slot holds a flying bullet
    bullet_x: Tensor  # [B, K]
    bullet_y: Tensor  # [B, K]
    bullet_last_x: Tensor  # [B, K] position before the last move (bullet-bullet segments)
    bullet_last_y: Tensor  # [B, K]
    bullet_heading: Tensor  # [B, K]
    bullet_power: Tensor  # [B, K]
    bullet_owner: Tensor  # [B, K] int64 robot index, fixed per slot
    # --- battles ----------------------------------------------------------------------------
    width: Tensor  # [B] field width, px
    height: Tensor  # [B] field height, px
    gun_cooling_rate: Tensor  # [B] heat/turn
    inactivity_time: Tensor  # [B] int64 turns
    round_tail_turns: Tensor  # [B] int64 turns run after the decisive turn
    time: Tensor  # [B] int64 turn of the current round (0 = start state)
    round: Tensor  # [B] int64 round index
    total_turns: Tensor  # [B] int64 turns of all rounds so far
    inactive_turn_count: Tensor  # [B] int64 (spec §11)
    inactivity_energy: Tensor  # [B] float, carried across rounds (spec §11)
    round_over: Tensor  # [B] bool, one team remains (the tail may still run)
    decided_turn: Tensor  # [B] int64 decisive turn of the round, -1 while undecided
    seed: Tensor  # [B] int64
    battle_id: Tensor  # [B] int64, identifies the battle's random streams

    @property
    def num_battles(self) -> int:
        return self.x.shape[0]

    @property
    def num_robots(self) -> int:
        return self.x.shape[1]

    @property
    def bullets_per_robot(self) -> int:
        return self.bullet_active.shape[1] // self.x.shape[1]

    @property
    def round_done(self) -> Tensor:
        """``[B]`` bool: the round and its tail are over; start the next round now."""
        return self.round_over & (self.time >= self.decided_turn + self.round_tail_turns)

    def replace(self, **changes: Tensor) -> ArenaState:
        return replace(self, **changes)

    def index(self, idx) -> ArenaState:
        """The battles ``idx`` (a slice, index tensor or bool mask over B) as a new state."""
        return ArenaState(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    def to(self, device=None, dtype: torch.dtype | None = None) -> ArenaState:
        """Moves to ``device``; ``dtype`` converts the floating fields."""
        out = {}
        for f in fields(self):
            t = getattr(self, f.name)
            out[f.name] = t.to(device=device, dtype=dtype if (dtype and t.is_floating_point()) else t.dtype)
        return ArenaState(**out)

    @staticmethod
    def cat(states: list[ArenaState]) -> ArenaState:
        """Concatenates battles of states with the same N and K."""
        return ArenaState(**{f.name: torch.cat([getattr(s, f.name) for s in states]) for f in fields(ArenaState)})


def bullet_slots_needed(width: float, height: float, gun_cooling_rate: float) -> int:
    """Bullet slots per robot that can never overflow on this field (DESIGN §7).

    A robot fires at most once per turn, and only when its gun heat (at least 1 + p / 5 after a
    shot) has cooled to 0, while a bullet lives at most diagonal / speed(p) turns. The bound is
    the worst case over powers of ``ceil(flight turns / shot interval) + 1``.
    """
    diagonal = math.hypot(width, height)
    worst = 1
    steps = 290
    for i in range(steps + 1):
        p = MIN_BULLET_POWER + (MAX_BULLET_POWER - MIN_BULLET_POWER) * i / steps
        flight = math.ceil(diagonal / (BULLET_SPEED_BASE - BULLET_SPEED_PER_POWER * p)) + 1
        interval = max(1, math.floor((GUN_HEAT_BASE + p / GUN_HEAT_POWER_DIVISOR) / gun_cooling_rate))
        worst = max(worst, math.ceil(flight / interval) + 1)
    return worst
