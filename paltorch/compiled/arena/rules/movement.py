"""Body, gun and radar turns and the robot's move, scalar; twin of ``paltorch.arena.rules.movement``
(RobotPeer.updateHeading / updateGunHeading / updateRadarHeading / updateMovement / getNewVelocity;
spec §4, §5).

Same expressions as the torch functions, operation by operation; each function handles one robot
and returns a tuple where the torch one returns several tensors.
"""

from __future__ import annotations

import math

import numpy as np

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
from paltorch.arena.rules.movement import _STOP_TURNS
from paltorch.compiled.arena.angles import is_near, normal_absolute_angle, normal_near_absolute_angle
from paltorch.compiled.arena.jit import jit


@jit
def _min(a: float, b: float) -> float:
    """``torch.minimum`` of two non-NaN floats (the first one if equal, as torch)."""
    return a if a <= b else b


@jit
def _max(a: float, b: float) -> float:
    """``torch.maximum`` of two non-NaN floats (the first one if equal, as torch)."""
    return a if a >= b else b


@jit
def turn_rate(velocity: float, max_turn_rate: float) -> float:
    """Body turn rate, rad/turn: ``min(maxTurnRate, (0.4 + 0.6 (1 - |v| / 8)) 10 deg)`` (spec §5.1)."""
    rate = (TURN_RATE_BASE_FRACTION + TURN_RATE_SPEED_FRACTION * (1 - abs(velocity) / MAX_VELOCITY)) * (
        MAX_TURN_RATE_RADIANS
    )
    return _min(max_turn_rate, rate)


@jit
def speed_for_distance(distance: float) -> float:
    """``RobotPeer.getMaxVelocity(d)``: fastest speed from which ``d >= 0`` px can still be stopped on."""
    decel_time = _max(np.ceil((math.sqrt((4 * 2 / DECELERATION) * distance + 1) - 1) / 2), 1.0)
    if math.isinf(decel_time):
        return MAX_VELOCITY
    decel_dist = (decel_time / 2.0) * (decel_time - 1) * DECELERATION
    return (decel_time - 1) * DECELERATION + (distance - decel_dist) / decel_time


@jit
def max_decel(speed: float) -> float:
    """``RobotPeer.maxDecel``: speed change in one turn of braking from ``speed`` then accelerating."""
    decel_time = speed / DECELERATION
    accel_time = 1 - decel_time
    return _min(decel_time, 1.0) * DECELERATION + _max(accel_time, 0.0) * ACCELERATION


@jit
def new_velocity(velocity: float, distance: float, max_velocity: float) -> float:
    """``RobotPeer.getNewVelocity``: the velocity of this turn (spec §4.2)."""
    mirror = distance < 0
    v = -velocity if mirror else velocity
    d = -distance if mirror else distance
    goal = max_velocity if math.isinf(d) else _min(speed_for_distance(d), max_velocity)
    if v >= 0:
        out = _max(v - DECELERATION, _min(goal, v + ACCELERATION))
    else:
        out = _max(v - ACCELERATION, _min(goal, v + max_decel(-v)))
    return -out if mirror else out


@jit
def distance_to_stop(velocity: float) -> float:
    """``RobotPeer.getDistanceTraveledUntilStop``: px covered while braking to 0 from ``|v|``."""
    speed = abs(velocity)
    total = 0.0
    for _ in range(_STOP_TURNS):
        speed = _max(speed - DECELERATION, 0.0)  # getNewVelocity(s, 0) for s >= 0
        total = total + speed
    return total


@jit
def _clamped_step(remaining: float, rate: float) -> float:
    """The turn of this turn: ``remaining`` limited to ``+-rate`` (the branches of updateHeading)."""
    return _max(_min(remaining, rate), -rate)


@jit
def turn_body(
    heading: float,
    gun_heading: float,
    radar_heading: float,
    body_remaining: float,
    gun_remaining: float,
    radar_remaining: float,
    velocity: float,
    max_turn_rate: float,
    adjust_gun: bool,
    adjust_radar: bool,
    blocked: bool,
) -> tuple[float, float, float, float, float, float]:
    """``RobotPeer.updateHeading``: the body turn carries gun and radar (spec §5.2-5.4).

    Returns:
        heading, gun_heading, radar_heading, body_remaining, gun_remaining, radar_remaining.
    """
    step = 0.0 if blocked else _clamped_step(body_remaining, turn_rate(velocity, max_turn_rate))
    turned = (not blocked) and (body_remaining != 0)
    heading = heading + step
    body_remaining = body_remaining - step
    if turned:
        heading = normal_near_absolute_angle(heading) if body_remaining == 0 else normal_absolute_angle(heading)
    if adjust_gun:
        gun_remaining = gun_remaining - step
    if adjust_radar:
        radar_remaining = radar_remaining - step
    return heading, gun_heading + step, radar_heading + step, body_remaining, gun_remaining, radar_remaining


@jit
def turn_gun(
    gun_heading: float, radar_heading: float, gun_remaining: float, radar_remaining: float, adjust_radar: bool
) -> tuple[float, float, float, float]:
    """``RobotPeer.updateGunHeading``: up to 20 deg/turn, carrying the radar (spec §5.2).

    Returns:
        gun_heading (normalised every turn), radar_heading, gun_remaining, radar_remaining.
    """
    step = _clamped_step(gun_remaining, GUN_TURN_RATE_RADIANS)
    if adjust_radar:
        radar_remaining = radar_remaining - step
    return normal_absolute_angle(gun_heading + step), radar_heading + step, gun_remaining - step, radar_remaining


@jit
def turn_radar(radar_heading: float, radar_remaining: float) -> tuple[float, float]:
    """``RobotPeer.updateRadarHeading``: up to 45 deg/turn; normalised every turn (spec §5.2)."""
    step = _clamped_step(radar_remaining, RADAR_TURN_RATE_RADIANS)
    return normal_absolute_angle(radar_heading + step), radar_remaining - step


@jit
def move(
    x: float,
    y: float,
    heading: float,
    velocity: float,
    distance_remaining: float,
    max_velocity: float,
    over_driving: bool,
) -> tuple[float, float, float, float, bool, bool]:
    """``RobotPeer.updateMovement`` of a living robot: new velocity, then a step along the heading.

    The over-driving flag stops a robot that braked to 0 having passed its target (spec §4.3).

    Returns:
        x, y, velocity, distance_remaining, over_driving, moved (``velocity != 0``: refresh the box).
    """
    d = 0.0 if math.isnan(distance_remaining) else distance_remaining
    v = new_velocity(velocity, d, max_velocity)
    stopped = is_near(v, 0.0) and over_driving
    if stopped:
        d = 0.0
    od = over_driving and not stopped
    if not (d * v < 0):  # Math.signum(d v) != -1
        od = distance_to_stop(v) > abs(d)
    moved = v != 0
    if moved:
        x = x + v * math.sin(heading)
        y = y + v * math.cos(heading)
    return x, y, v, d - v, od, moved
