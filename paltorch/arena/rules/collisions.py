"""Robot-wall and robot-robot collisions (RobotPeer.checkWallCollision / checkRobotCollision;
spec §7, §8).

Robocode checks robots one at a time in random order; here all robots of a battle are resolved at
once, each against the other robots' boxes as they were at the start of the robot phase. This
differs from Robocode only when two *moving* robots touch in the same turn (DESIGN §3.1).
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.constants import (
    HALF_PI,
    PI,
    ROBOT_HALF_WIDTH,
    THREE_HALF_PI,
    WALL_DAMAGE_OFFSET,
    WALL_DAMAGE_SPEED_FACTOR,
)
from paltorch.arena.geometry import boxes_intersect


def wall_hit_damage(velocity: Tensor) -> Tensor:
    """``Rules.getWallHitDamage``: ``max(|v| / 2 - 1, 0)``."""
    return torch.clamp(velocity.abs() * WALL_DAMAGE_SPEED_FACTOR - WALL_DAMAGE_OFFSET, min=0.0)


def wall_contacts(x: Tensor, y: Tensor, width: Tensor, height: Tensor) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """Is the robot box (centre x, y) past the left, right, bottom, top wall? Touching is no hit.

    Args:
        x, y: ``[B, N]`` robot centres. width, height: ``[B, 1]`` field size.

    Returns:
        left, right, bottom, top ``[B, N]`` bool, each on its own (``hit_walls`` picks the first).
    """
    return x < ROBOT_HALF_WIDTH, x > width - ROBOT_HALF_WIDTH, y < ROBOT_HALF_WIDTH, y > height - ROBOT_HALF_WIDTH


def boxes_overlap(box_x: Tensor, box_y: Tensor, other_box_x: Tensor, other_box_y: Tensor) -> Tensor:
    """``[B, N, N]``: robot i's box (``box_*``) strictly overlaps robot j's (``other_box_*``); i == j included."""
    return boxes_intersect(
        box_x[..., :, None], box_y[..., :, None], other_box_x[..., None, :], other_box_y[..., None, :]
    )


def hit_walls(
    x: Tensor,
    y: Tensor,
    heading: Tensor,
    velocity: Tensor,
    width: Tensor,
    height: Tensor,
    active: Tensor,
    contacts: Callable = wall_contacts,
) -> tuple[Tensor, Tensor, Tensor, Tensor, Tensor]:
    """``RobotPeer.checkWallCollision``: the first violated wall (left, right, bottom, top) only.

    The robot is moved back along its heading line (not slid along the wall) unless the heading is
    a multiple of pi/2, then clamped into the field (spec §7).

    Args:
        x, y, heading, velocity: ``[B, N]`` after this turn's move.
        width, height: ``[B, 1]`` field size.
        active: ``[B, N]`` living robots.
        contacts: the geometric test, ``wall_contacts`` or one with its signature.

    Returns:
        x, y, hit ``[B, N]`` bool, bearing (HitWall), damage (from this turn's velocity).
    """
    min_x = min_y = ROBOT_HALF_WIDTH
    max_x = width - ROBOT_HALF_WIDTH
    max_y = height - ROBOT_HALF_WIDTH
    left, right, bottom, top = contacts(x, y, width, height)
    right = ~left & right
    bottom = ~left & ~right & bottom
    top = ~left & ~right & ~bottom & top
    hit = active & (left | right | bottom | top)
    adjust_x = torch.where(left, min_x - x, torch.where(right, max_x - x, 0.0))
    adjust_y = torch.where(bottom, min_y - y, torch.where(top, max_y - y, 0.0))
    wall_angle = torch.where(left, THREE_HALF_PI, torch.where(right, HALF_PI, torch.full_like(heading, PI)))
    # The top wall evaluates normalRelativeAngle(-heading): -0.0 at heading 0 [T:c t=284].
    bearing = torch.where(top, normal_relative_angle(-heading), normal_relative_angle(wall_angle - heading))
    oblique = torch.fmod(heading, HALF_PI) != 0
    tan_h = torch.tan(heading)
    adjust_x = torch.where(oblique & (adjust_x == 0), adjust_y * tan_h, adjust_x)
    adjust_y = torch.where(oblique & (adjust_y == 0) & (left | right), adjust_x / tan_h, adjust_y)
    new_x = torch.minimum(torch.maximum(x + adjust_x, torch.full_like(x, min_x)), max_x.expand_as(x))
    new_y = torch.minimum(torch.maximum(y + adjust_y, torch.full_like(y, min_y)), max_y.expand_as(y))
    return (
        torch.where(hit, new_x, x),
        torch.where(hit, new_y, y),
        hit,
        torch.where(hit, bearing, 0.0),
        torch.where(hit, wall_hit_damage(velocity), 0.0),
    )


def ram_robots(
    x: Tensor,
    y: Tensor,
    heading: Tensor,
    velocity: Tensor,
    box_x: Tensor,
    box_y: Tensor,
    other_box_x: Tensor,
    other_box_y: Tensor,
    active: Tensor,
    overlap_fn: Callable = boxes_overlap,
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """``RobotPeer.checkRobotCollision``: which robot each robot rams at fault, if any (spec §8).

    A robot is at fault when it drives towards an overlapping robot (v > 0 and the other within
    +-90 deg of its heading, or v < 0 and behind it). Robocode tests the others in index order
    and, once at fault (v = 0), never again in the same turn: the victim is the first such robot.

    Args:
        x, y, heading, velocity: ``[B, N]`` after the move and wall check.
        box_x, box_y: ``[B, N]`` each robot's own box now.
        other_box_x, other_box_y: ``[B, N]`` boxes the others are tested with.
        active: ``[B, N]`` living robots.
        overlap_fn: the geometric test, ``boxes_overlap`` or one with its signature.

    Returns:
        victim ``[B, N]`` int64 (-1 none), angle ``[B, N]`` (absolute, rammer -> victim),
        bearing ``[B, N]`` (victim relative to the rammer's body), at_fault ``[B, N]`` bool.
    """
    n = x.shape[-1]
    overlap = overlap_fn(box_x, box_y, other_box_x, other_box_y)
    eye = torch.eye(n, dtype=torch.bool, device=x.device)
    overlap = overlap & ~eye & active[..., :, None] & active[..., None, :] & (velocity != 0)[..., :, None]  # [B, N, N]
    b, i, j = overlap.nonzero(as_tuple=True)  # [P] touching pairs (rare): the exact rule runs on these
    angle = mathfn.atan2(x[b, j] - x[b, i], y[b, j] - y[b, i])
    bearing = normal_relative_angle(angle - heading[b, i])
    v = velocity[b, i]
    ahead = (bearing > -HALF_PI) & (bearing < HALF_PI)
    behind = (bearing < -HALF_PI) | (bearing > HALF_PI)
    fault = ((v > 0) & ahead) | ((v < 0) & behind)
    b, i, j, angle, bearing = b[fault], i[fault], j[fault], angle[fault], bearing[fault]
    first = torch.full(x.shape, n, dtype=torch.int64, device=x.device)
    first.view(-1).scatter_reduce_(0, b * n + i, j, reduce="amin")  # lowest index (Robocode's loop)
    at_fault = first < n
    chosen = first[b, i] == j
    victim = torch.where(at_fault, first, -1)
    ram_angle = torch.zeros_like(x)
    ram_bearing = torch.zeros_like(x)
    ram_angle[b[chosen], i[chosen]] = angle[chosen]
    ram_bearing[b[chosen], i[chosen]] = bearing[chosen]
    return victim, ram_angle, ram_bearing, at_fault
