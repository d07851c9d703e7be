"""Gunner (Table 4): aims and fires once (DESIGN §3.4).

Actions: 0 do not fire, 1 fire at the target's last known position, 2 at the mean known enemy
position, 3 lead the target: aim at the linear-prediction intercept of a bullet with the target
moving on from its last known position at its last known velocity and heading. Each turn the gun
turns toward the aim point; it fires once, with ``Tactics.fire_power``, when the gun is cool and
within ``aim_tolerance_deg`` of the aim. The action completes when that bullet has ended (hit,
miss, bullet collision), after ``gunner_max_turns``, or after ``idle_turns`` for "do not fire" or
when there was nothing to aim at.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.constants import BULLET_SPEED_BASE, BULLET_SPEED_PER_POWER, ROBOT_HALF_WIDTH
from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState
from paltorch.robots.perception import Perception, mean_position, relations
from paltorch.robots.tactics import Tactics

NUM_ACTIONS = 4
DO_NOT_FIRE, FIRE_AT_TARGET, FIRE_AT_GROUP, LEAD_TARGET = range(NUM_ACTIONS)


def _track(values: Tensor, target: Tensor) -> Tensor:
    """``[B, N]`` the observer's track value ``[B, N, N]`` of its target."""
    return torch.gather(values, -1, target.clamp(min=0)[..., None]).squeeze(-1)


def intercept(
    x: Tensor, y: Tensor, tx: Tensor, ty: Tensor, heading: Tensor, velocity: Tensor, bullet_speed: float
) -> tuple[Tensor, Tensor]:
    """Where a bullet fired now from ``(x, y)`` meets a target at ``(tx, ty)`` moving straight on.

    Solves ``|d + v T| = s T`` for the smallest T > 0 (``d`` target minus shooter, ``v`` the target's
    velocity vector, ``s`` the bullet speed > |v|, so exactly one root is positive). ``[B, N]`` each.
    """
    vx, vy = velocity * torch.sin(heading), velocity * torch.cos(heading)
    dx, dy = tx - x, ty - y
    a = vx * vx + vy * vy - bullet_speed * bullet_speed  # < 0
    b = 2.0 * (dx * vx + dy * vy)
    c = dx * dx + dy * dy
    disc = torch.clamp(b * b - 4.0 * a * c, min=0.0)
    t_hit = (-b - torch.sqrt(disc)) / (2.0 * a)
    return tx + vx * t_hit, ty + vy * t_hit


def aim_point(
    action: Tensor, target: Tensor, p: Perception, state: ArenaState, tactics: Tactics
) -> tuple[Tensor, Tensor, Tensor]:
    """``[B, N]`` aim x, y and whether there is something to aim at."""
    enemy, _ = relations(state.team)
    ex, ey, any_enemy = mean_position(p, enemy)
    has_target = (target >= 0) & _track(p.known, target)
    tx, ty = _track(p.x, target), _track(p.y, target)
    th, tv = _track(p.heading, target), _track(p.velocity, target)
    # the target moved on since it was seen (linear prediction from the last scan)
    age = (state.time[:, None] - _track(p.seen_time, target)).clamp(min=0).to(tx.dtype)
    px = tx + tv * age * torch.sin(th)
    py = ty + tv * age * torch.cos(th)
    speed = BULLET_SPEED_BASE - BULLET_SPEED_PER_POWER * tactics.fire_power
    lx, ly = intercept(state.x, state.y, px, py, th, tv, speed)
    lx = torch.minimum(
        torch.maximum(lx, torch.full_like(lx, ROBOT_HALF_WIDTH)), state.width[:, None] - ROBOT_HALF_WIDTH
    )
    ly = torch.minimum(
        torch.maximum(ly, torch.full_like(ly, ROBOT_HALF_WIDTH)), state.height[:, None] - ROBOT_HALF_WIDTH
    )
    ax = torch.where(action == FIRE_AT_TARGET, tx, torch.where(action == FIRE_AT_GROUP, ex, lx))
    ay = torch.where(action == FIRE_AT_TARGET, ty, torch.where(action == FIRE_AT_GROUP, ey, ly))
    has = torch.where(action == DO_NOT_FIRE, False, torch.where(action == FIRE_AT_GROUP, any_enemy, has_target))
    return ax, ay, has


def gun_orders(
    ax: Tensor, ay: Tensor, has_aim: Tensor, fired: Tensor, state: ArenaState, tactics: Tactics
) -> tuple[Tensor, Tensor]:
    """``[B, N]`` gun turn toward the aim (0 without one) and whether to fire now."""
    turn = torch.where(
        has_aim, normal_relative_angle(mathfn.atan2(ax - state.x, ay - state.y) - state.gun_heading), 0.0
    )
    tolerance = math.radians(tactics.aim_tolerance_deg)
    fire = has_aim & ~fired & (state.gun_heat == 0) & (turn.abs() <= tolerance) & state.alive
    return turn, fire


def bullet_ended(slot: Tensor, events: TurnEvents) -> Tensor:
    """``[B, N]`` the bullet in ``slot [B, N]`` (-1 none) hit, missed or met a bullet this turn."""
    over = (events.bullet_victim >= 0) | events.bullet_missed | (events.bullet_hit_bullet >= 0)  # [B, K]
    return (slot >= 0) & torch.gather(over, 1, slot.clamp(min=0))


def completed(
    action: Tensor, elapsed: Tensor, fired: Tensor, ended: Tensor, has_aim: Tensor, tactics: Tactics
) -> Tensor:
    """``[B, N]`` the bullet ended, or the action ran out of turns."""
    idle = (action == DO_NOT_FIRE) | (~fired & ~has_aim)
    return ended | (elapsed >= tactics.gunner_max_turns) | (idle & (elapsed >= tactics.idle_turns))
