"""Robot-wall and robot-robot collisions, scalar; twin of ``paltorch.arena.rules.collisions``
(RobotPeer.checkWallCollision / checkRobotCollision; spec §7, §8).

Robots are processed one at a time in index order (Robocode: a random order), so ``ram_robots``
tests the other robots' boxes and positions as they are at that moment: robots already moved this
turn with their new boxes, the others with last turn's (the torch engine tests every robot against
the boxes of the start of the robot phase).
"""

from __future__ import annotations

import math

import numpy as np

from paltorch.arena.constants import (
    HALF_PI,
    PI,
    ROBOT_HALF_WIDTH,
    THREE_HALF_PI,
    WALL_DAMAGE_OFFSET,
    WALL_DAMAGE_SPEED_FACTOR,
)
from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.geometry import boxes_intersect
from paltorch.compiled.arena.jit import jit, jit_inline


@jit
def wall_hit_damage(velocity: float) -> float:
    """``Rules.getWallHitDamage``: ``max(|v| / 2 - 1, 0)``."""
    d = abs(velocity) * WALL_DAMAGE_SPEED_FACTOR - WALL_DAMAGE_OFFSET
    return d if d >= 0.0 else 0.0


@jit
def wall_contacts(x: float, y: float, width: float, height: float) -> tuple[bool, bool, bool, bool]:
    """Is the robot box (centre x, y) past the left, right, bottom, top wall? Touching is no hit."""
    return x < ROBOT_HALF_WIDTH, x > width - ROBOT_HALF_WIDTH, y < ROBOT_HALF_WIDTH, y > height - ROBOT_HALF_WIDTH


@jit
def hit_walls(
    x: float, y: float, heading: float, velocity: float, width: float, height: float
) -> tuple[float, float, bool, float, float]:
    """``RobotPeer.checkWallCollision`` of a living robot: the first violated wall (left, right,
    bottom, top) only; moved back along its heading line unless the heading is a multiple of pi/2,
    then clamped into the field (spec §7).

    Returns:
        x, y, hit, bearing (HitWall), damage (from this turn's velocity).
    """
    min_x = min_y = ROBOT_HALF_WIDTH
    max_x = width - ROBOT_HALF_WIDTH
    max_y = height - ROBOT_HALF_WIDTH
    left, right, bottom, top = wall_contacts(x, y, width, height)
    right = (not left) and right
    bottom = (not left) and (not right) and bottom
    top = (not left) and (not right) and (not bottom) and top
    if not (left or right or bottom or top):
        return x, y, False, 0.0, 0.0
    adjust_x = (min_x - x) if left else ((max_x - x) if right else 0.0)
    adjust_y = (min_y - y) if bottom else ((max_y - y) if top else 0.0)
    wall_angle = THREE_HALF_PI if left else (HALF_PI if right else PI)
    # The top wall evaluates normalRelativeAngle(-heading): -0.0 at heading 0 [T:c t=284].
    bearing = normal_relative_angle(-heading) if top else normal_relative_angle(wall_angle - heading)
    oblique = np.fmod(heading, HALF_PI) != 0
    tan_h = math.tan(heading)
    if oblique and adjust_x == 0:
        adjust_x = adjust_y * tan_h
    if oblique and adjust_y == 0 and (left or right):
        adjust_y = adjust_x / tan_h
    new_x = x + adjust_x
    new_x = new_x if new_x >= min_x else min_x
    new_x = new_x if new_x <= max_x else max_x
    new_y = y + adjust_y
    new_y = new_y if new_y >= min_y else min_y
    new_y = new_y if new_y <= max_y else max_y
    return new_x, new_y, True, bearing, wall_hit_damage(velocity)


@jit_inline
def ram_robots(b: int, st, i: int) -> tuple[int, float, float]:
    """``RobotPeer.checkRobotCollision`` of robot ``i`` after its move and wall check (spec §8).

    The others are tested in index order against their boxes as they are now; robot ``i`` is at
    fault against the first overlapping living robot it drives towards (v > 0 and the other within
    +-90 deg of its heading, or v < 0 and behind it). Once at fault its velocity is 0, so no later
    robot of the loop can make it at fault again: that first robot is the victim.

    Returns:
        victim (-1 none), angle (absolute, rammer -> victim, atan2 of the centres as they are now),
        bearing (victim relative to the rammer's body).
    """
    v = st.velocity[b, i]
    if v == 0:
        return -1, 0.0, 0.0
    x, y, heading = st.x[b, i], st.y[b, i], st.heading[b, i]
    ax, ay = st.box_x[b, i], st.box_y[b, i]
    for j in range(st.x.shape[1]):
        if j == i or not st.alive[b, j]:
            continue
        if not boxes_intersect(ax, ay, st.box_x[b, j], st.box_y[b, j]):
            continue
        angle = fdlibm.atan2(st.x[b, j] - x, st.y[b, j] - y)
        bearing = normal_relative_angle(angle - heading)
        ahead = (bearing > -HALF_PI) and (bearing < HALF_PI)
        behind = (bearing < -HALF_PI) or (bearing > HALF_PI)
        if (v > 0 and ahead) or (v < 0 and behind):
            return j, angle, bearing
    return -1, 0.0, 0.0
