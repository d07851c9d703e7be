"""Body, gun and radar turns and the robot's move (RobotPeer.updateHeading / updateGunHeading /
updateRadarHeading / updateMovement / getNewVelocity; spec §4, §5).

All functions are shape-preserving over ``[...]``; float expressions follow the Java source
operation by operation, because several observable effects depend on the exact rounding.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena.angles import is_near, normal_absolute_angle, normal_near_absolute_angle
from paltorch.arena.constants import (
    ACCELERATION,
    DECELERATION,
    GUN_TURN_RATE_RADIANS,
    MAX_TURN_RATE_RADIANS,
    MAX_VELOCITY,
    RADAR_TURN_RATE_RADIANS,
    TURN_RATE_BASE_FRACTION,
    TURN_RATE_SPEED_FRACTION,
)

# Braking from MAX_VELOCITY by DECELERATION takes at most this many turns (8 -> 6, 4, 2, 0).
_STOP_TURNS = 4


def turn_rate(velocity: Tensor, max_turn_rate: Tensor) -> Tensor:
    """Body turn rate, rad/turn: ``min(maxTurnRate, (0.4 + 0.6 (1 - |v| / 8)) 10 deg)`` (spec §5.1).

    ``velocity`` is the previous turn's: the body turns before the new velocity is computed.
    """
    rate = (TURN_RATE_BASE_FRACTION + TURN_RATE_SPEED_FRACTION * (1 - velocity.abs() / MAX_VELOCITY)) * (
        MAX_TURN_RATE_RADIANS
    )
    return torch.minimum(max_turn_rate, rate)


def speed_for_distance(distance: Tensor) -> Tensor:
    """``RobotPeer.getMaxVelocity(d)``: fastest speed from which ``d >= 0`` px can still be stopped on."""
    decel_time = torch.clamp(torch.ceil((torch.sqrt((4 * 2 / DECELERATION) * distance + 1) - 1) / 2), min=1.0)
    decel_dist = (decel_time / 2.0) * (decel_time - 1) * DECELERATION
    speed = (decel_time - 1) * DECELERATION + (distance - decel_dist) / decel_time
    return torch.where(torch.isinf(decel_time), MAX_VELOCITY, speed)


def max_decel(speed: Tensor) -> Tensor:
    """``RobotPeer.maxDecel``: speed change in one turn of braking from ``speed`` then accelerating."""
    decel_time = speed / DECELERATION
    accel_time = 1 - decel_time
    return torch.clamp(decel_time, max=1.0) * DECELERATION + torch.clamp(accel_time, min=0.0) * ACCELERATION


def new_velocity(velocity: Tensor, distance: Tensor, max_velocity: Tensor) -> Tensor:
    """``RobotPeer.getNewVelocity``: the velocity of this turn (spec §4.2).

    A negative distance mirrors to the forward case; brake by at most 2, accelerate by at most 1.
    """
    mirror = distance < 0
    v = torch.where(mirror, -velocity, velocity)
    d = torch.where(mirror, -distance, distance)
    goal = torch.where(torch.isinf(d), max_velocity, torch.minimum(speed_for_distance(d), max_velocity))
    forward = torch.maximum(v - DECELERATION, torch.minimum(goal, v + ACCELERATION))
    backward = torch.maximum(v - ACCELERATION, torch.minimum(goal, v + max_decel(-v)))
    out = torch.where(v >= 0, forward, backward)
    return torch.where(mirror, -out, out)


def distance_to_stop(velocity: Tensor) -> Tensor:
    """``RobotPeer.getDistanceTraveledUntilStop``: px covered while braking to 0 from ``|v|``."""
    speed = velocity.abs()
    total = torch.zeros_like(speed)
    for _ in range(_STOP_TURNS):
        speed = torch.clamp(speed - DECELERATION, min=0.0)  # getNewVelocity(s, 0) for s >= 0
        total = total + speed
    return total


def _clamped_step(remaining: Tensor, rate: Tensor | float) -> Tensor:
    """The turn of this turn: ``remaining`` limited to ``+-rate`` (the branches of updateHeading)."""
    return (
        torch.clamp(remaining, -rate, rate)
        if isinstance(rate, float)
        else torch.maximum(torch.minimum(remaining, rate), -rate)
    )


def turn_body(
    heading: Tensor,
    gun_heading: Tensor,
    radar_heading: Tensor,
    body_remaining: Tensor,
    gun_remaining: Tensor,
    radar_remaining: Tensor,
    velocity: Tensor,
    max_turn_rate: Tensor,
    adjust_gun: Tensor,
    adjust_radar: Tensor,
    blocked: Tensor,
) -> tuple[Tensor, Tensor, Tensor, Tensor, Tensor, Tensor]:
    """``RobotPeer.updateHeading``: the body turn carries gun and radar (spec §5.2-5.4).

    With an adjust flag the carried part is taken off that part's own remaining turn. ``blocked``
    (at fault in a ram last turn, or dead) skips the turn entirely. The body heading is
    normalised only in a turn it turned: near-absolute once the turn is complete.

    Returns:
        heading, gun_heading, radar_heading, body_remaining, gun_remaining, radar_remaining.
    """
    step = torch.where(blocked, 0.0, _clamped_step(body_remaining, turn_rate(velocity, max_turn_rate)))
    turned = ~blocked & (body_remaining != 0)
    heading = heading + step
    body_remaining = body_remaining - step
    heading = torch.where(
        turned,
        torch.where(body_remaining == 0, normal_near_absolute_angle(heading), normal_absolute_angle(heading)),
        heading,
    )
    gun_remaining = torch.where(adjust_gun, gun_remaining - step, gun_remaining)
    radar_remaining = torch.where(adjust_radar, radar_remaining - step, radar_remaining)
    return heading, gun_heading + step, radar_heading + step, body_remaining, gun_remaining, radar_remaining


def turn_gun(
    gun_heading: Tensor, radar_heading: Tensor, gun_remaining: Tensor, radar_remaining: Tensor, adjust_radar: Tensor
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """``RobotPeer.updateGunHeading``: up to 20 deg/turn, carrying the radar (spec §5.2).

    Returns:
        gun_heading (normalised every turn), radar_heading, gun_remaining, radar_remaining.
    """
    step = _clamped_step(gun_remaining, GUN_TURN_RATE_RADIANS)
    radar_remaining = torch.where(adjust_radar, radar_remaining - step, radar_remaining)
    return normal_absolute_angle(gun_heading + step), radar_heading + step, gun_remaining - step, radar_remaining


def turn_radar(radar_heading: Tensor, radar_remaining: Tensor) -> tuple[Tensor, Tensor]:
    """``RobotPeer.updateRadarHeading``: up to 45 deg/turn; normalised every turn (spec §5.2)."""
    step = _clamped_step(radar_remaining, RADAR_TURN_RATE_RADIANS)
    return normal_absolute_angle(radar_heading + step), radar_remaining - step


def move(
    x: Tensor,
    y: Tensor,
    heading: Tensor,
    velocity: Tensor,
    distance_remaining: Tensor,
    max_velocity: Tensor,
    over_driving: Tensor,
    active: Tensor,
) -> tuple[Tensor, Tensor, Tensor, Tensor, Tensor, Tensor]:
    """``RobotPeer.updateMovement``: new velocity, then a step along the (already turned) heading.

    The over-driving flag stops a robot that braked to 0 having passed its target (spec §4.3).
    Robots with ``active`` False (dead) are left unchanged.

    Returns:
        x, y, velocity, distance_remaining, over_driving, moved (``velocity != 0``: refresh the box).
    """
    d = torch.nan_to_num(distance_remaining, nan=0.0, posinf=float("inf"), neginf=float("-inf"))
    v = new_velocity(velocity, d, max_velocity)
    stopped = is_near(v, 0.0) & over_driving
    d = torch.where(stopped, 0.0, d)
    od = over_driving & ~stopped
    od = torch.where(d * v < 0, od, distance_to_stop(v) > d.abs())  # Math.signum(d v) != -1
    moved = active & (v != 0)
    new_x = torch.where(moved, x + v * torch.sin(heading), x)
    new_y = torch.where(moved, y + v * torch.cos(heading), y)
    return (
        new_x,
        new_y,
        torch.where(active, v, velocity),
        torch.where(active, d - v, distance_remaining),
        torch.where(active, od, over_driving),
        moved,
    )
