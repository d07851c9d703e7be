"""Driver (Table 5) of one robot, scalar; twin of ``paltorch.robots.roles.driver``.

Same numbers as the torch functions. What differs: ``plan_move`` takes one robot, the arrays it
reads (names as in ``compiled.robots.perception``) and its two PROGRAM-stream numbers, and
computes only the mean position its action moves relative to.
"""

from __future__ import annotations

import math

from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.jit import jit
from paltorch.compiled.robots.perception import ENEMIES, MATES, mean_position
from paltorch.robots.roles.driver import ADVANCE, DO_NOT_MOVE, RANDOM, RETREAT, SPREAD_OUT


@jit
def plan_move(
    b: int, i: int, action: int, x, y, heading, team, known, px, py, tac, u_heading: float, u_distance: float
):
    """``plan_move``: (body turn rad, distance px, idle) of a starting driver action of robot i.

    ``heading [B, N]``: the arena's body headings. ``u_heading``, ``u_distance``: the robot's
    numbers in [0, 1) (PROGRAM lanes ``2 i``, ``2 i + 1``). With nothing to move relative to, the
    move is "do not move" (idle, turn and distance 0).
    """
    if action == ADVANCE or action == RETREAT:
        ex, ey, any_enemy = mean_position(b, i, x, y, team, known, px, py, ENEMIES)
        if not any_enemy:
            return 0.0, 0.0, True
        toward_enemy = fdlibm.atan2(ex - x[b, i], ey - y[b, i])
        wanted = toward_enemy if action == ADVANCE else toward_enemy + math.pi
    elif action == SPREAD_OUT:
        mx, my, any_mate = mean_position(b, i, x, y, team, known, px, py, MATES)
        if not any_mate:
            return 0.0, 0.0, True
        wanted = fdlibm.atan2(x[b, i] - mx, y[b, i] - my)
    elif action == DO_NOT_MOVE:
        return 0.0, 0.0, True
    else:  # RANDOM (and any other id, as torch's where chain)
        wanted = 2.0 * math.pi * u_heading
    turn = normal_relative_angle(wanted - heading[b, i])
    if action == RANDOM:
        distance = tac.random_distance_min + (tac.random_distance_max - tac.random_distance_min) * u_distance
    else:
        distance = tac.move_distance
    return turn, distance, False


@jit
def collided(b: int, i: int, wall_hit, ram_victim) -> bool:
    """``collided``: robot i hit a wall, rammed a robot, or was rammed this turn (HitWall / HitRobot)."""
    if wall_hit[b, i] or ram_victim[b, i] >= 0:
        return True
    for j in range(ram_victim.shape[1]):
        if ram_victim[b, j] == i:
            return True
    return False


@jit
def completed(
    b: int, i: int, elapsed: int, idle: bool, distance_remaining, body_turn_remaining, wall_hit, ram_victim, tac
) -> bool:
    """``completed``: the move (after this turn) is done, collided, or ran out of turns; "do not move"
    after ``idle_turns``. ``distance_remaining, body_turn_remaining``: the arena's; ``wall_hit,
    ram_victim``: the turn's events."""
    if idle:
        return elapsed >= tac.idle_turns
    moved_out = distance_remaining[b, i] == 0 and body_turn_remaining[b, i] == 0
    return moved_out or collided(b, i, wall_hit, ram_victim) or elapsed >= tac.driver_max_turns
