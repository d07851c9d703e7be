"""Gunner (Table 4) of one robot, scalar; twin of ``paltorch.robots.roles.gunner``.

Same numbers as the torch functions (``sin`` / ``cos`` from the C library, ``atan2`` Java's: see
``compiled.robots.perception``, also for the array names). What differs: the functions take one
robot and the arrays they read; ``aim_point`` computes only the point its action aims at, and
nothing when there is nothing to aim at (the torch values there are never used).
"""

from __future__ import annotations

import math

from paltorch.arena.constants import BULLET_SPEED_BASE, BULLET_SPEED_PER_POWER, DEGREES_TO_RADIANS, ROBOT_HALF_WIDTH
from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.jit import jit
from paltorch.compiled.robots.perception import ENEMIES, mean_position
from paltorch.robots.roles.gunner import DO_NOT_FIRE, FIRE_AT_GROUP, FIRE_AT_TARGET


@jit
def _maximum(a: float, b: float) -> float:
    """``torch.maximum``: NaN if either is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@jit
def _minimum(a: float, b: float) -> float:
    """``torch.minimum``: NaN if either is NaN."""
    if a != a or b != b:
        return math.nan
    return a if a <= b else b


@jit
def intercept(x: float, y: float, tx: float, ty: float, heading: float, velocity: float, bullet_speed: float):
    """``intercept``: where a bullet fired now from (x, y) meets a target at (tx, ty) moving straight on
    (the smallest T > 0 with ``|d + v T| = s T``)."""
    vx = velocity * math.sin(heading)
    vy = velocity * math.cos(heading)
    dx = tx - x
    dy = ty - y
    a = vx * vx + vy * vy - bullet_speed * bullet_speed  # < 0
    bb = 2.0 * (dx * vx + dy * vy)
    c = dx * dx + dy * dy
    disc = bb * bb - 4.0 * a * c
    if disc < 0.0:  # torch.clamp(min=0); NaN stays NaN
        disc = 0.0
    t_hit = (-bb - math.sqrt(disc)) / (2.0 * a)
    return tx + vx * t_hit, ty + vy * t_hit


@jit
def aim_point(
    b: int, i: int, action: int, target: int, x, y, time, width, height, team, known, px, py, track_heading,
    track_velocity, seen_time, fire_power: float,
):  # fmt: skip
    """``aim_point``: (aim x, aim y, whether there is something to aim at) of robot i's gunner.

    ``time, width, height [B]``: the arena's; ``track_heading, track_velocity, seen_time [B, N, N]``:
    the perception's ``heading, velocity, seen_time``.
    """
    if action == DO_NOT_FIRE:
        return 0.0, 0.0, False
    if action == FIRE_AT_GROUP:
        return mean_position(b, i, x, y, team, known, px, py, ENEMIES)
    if not (target >= 0 and known[b, i, target]):
        return 0.0, 0.0, False
    tx = px[b, i, target]
    ty = py[b, i, target]
    if action == FIRE_AT_TARGET:
        return tx, ty, True
    # LEAD_TARGET (and any other id): the target moved on since it was seen (linear prediction)
    th = track_heading[b, i, target]
    tv = track_velocity[b, i, target]
    age = float(max(time[b] - seen_time[b, i, target], 0))
    tx_now = tx + tv * age * math.sin(th)
    ty_now = ty + tv * age * math.cos(th)
    speed = BULLET_SPEED_BASE - BULLET_SPEED_PER_POWER * fire_power
    lx, ly = intercept(x[b, i], y[b, i], tx_now, ty_now, th, tv, speed)
    lx = _minimum(_maximum(lx, ROBOT_HALF_WIDTH), width[b] - ROBOT_HALF_WIDTH)
    ly = _minimum(_maximum(ly, ROBOT_HALF_WIDTH), height[b] - ROBOT_HALF_WIDTH)
    return lx, ly, True


@jit
def gun_orders(
    b: int, i: int, ax: float, ay: float, has_aim: bool, fired: bool, x, y, gun_heading, gun_heat, alive,
    aim_tolerance_deg: float,
):  # fmt: skip
    """``gun_orders``: (gun turn toward the aim, 0 without one; whether to fire now)."""
    if not has_aim:
        return 0.0, False
    turn = normal_relative_angle(fdlibm.atan2(ax - x[b, i], ay - y[b, i]) - gun_heading[b, i])
    tolerance = aim_tolerance_deg * DEGREES_TO_RADIANS  # math.radians
    fire = not fired and gun_heat[b, i] == 0 and abs(turn) <= tolerance and alive[b, i]
    return turn, fire


@jit
def bullet_ended(b: int, slot: int, bullet_victim, bullet_missed, bullet_hit_bullet) -> bool:
    """``bullet_ended``: the bullet in ``slot`` (-1 none) hit, missed or met a bullet this turn (events ``[B, K]``)."""
    if slot < 0:
        return False
    return bullet_victim[b, slot] >= 0 or bullet_missed[b, slot] or bullet_hit_bullet[b, slot] >= 0


@jit
def completed(action: int, elapsed: int, fired: bool, ended: bool, has_aim: bool, tac) -> bool:
    """``completed``: the bullet ended, or the action ran out of turns ("do not fire" and nothing to
    aim at: after ``idle_turns``)."""
    idle = action == DO_NOT_FIRE or (not fired and not has_aim)
    return ended or elapsed >= tac.gunner_max_turns or (idle and elapsed >= tac.idle_turns)
