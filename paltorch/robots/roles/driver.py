"""Driver (Table 5): moves the robot (DESIGN §3.4).

Actions: 0 do not move, 1 advance toward / 2 retreat from the mean known enemy position, 3 spread
out away from the mean known teammate position, 4 a random heading and distance. A move sets the
body turn to the wanted heading and ``ahead(distance)`` together, so the robot drives while it
turns. With nothing to move relative to (no enemy / teammate known) the action is "do not move".
A move completes when its distance and turn are both done, on a wall or robot collision, or after
``driver_max_turns``; "do not move" after ``idle_turns``.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState
from paltorch.robots.perception import Perception, mean_position, relations
from paltorch.robots.tactics import Tactics

NUM_ACTIONS = 5
DO_NOT_MOVE, ADVANCE, RETREAT, SPREAD_OUT, RANDOM = range(NUM_ACTIONS)


def plan_move(
    action: Tensor, p: Perception, state: ArenaState, tactics: Tactics, uniform: Tensor
) -> tuple[Tensor, Tensor, Tensor]:
    """Orders of a starting driver action.

    Args:
        action: ``[B, N]``. uniform: ``[B, N, 2]`` numbers in [0, 1) for the random move.

    Returns:
        body turn ``[B, N]`` rad, distance ``[B, N]`` px, idle ``[B, N]`` bool (do not move).
    """
    enemy, mate = relations(state.team)
    ex, ey, any_enemy = mean_position(p, enemy)
    mx, my, any_mate = mean_position(p, mate)
    toward_enemy = mathfn.atan2(ex - state.x, ey - state.y)
    away_from_mates = mathfn.atan2(state.x - mx, state.y - my)
    random_heading = 2.0 * math.pi * uniform[..., 0]
    random_distance = (
        tactics.random_distance_min + (tactics.random_distance_max - tactics.random_distance_min) * uniform[..., 1]
    )
    wanted = torch.where(
        action == ADVANCE,
        toward_enemy,
        torch.where(
            action == RETREAT,
            toward_enemy + math.pi,
            torch.where(action == SPREAD_OUT, away_from_mates, random_heading),
        ),
    )
    idle = (
        (action == DO_NOT_MOVE)
        | (((action == ADVANCE) | (action == RETREAT)) & ~any_enemy)
        | ((action == SPREAD_OUT) & ~any_mate)
    )
    turn = torch.where(idle, 0.0, normal_relative_angle(wanted - state.heading))
    distance = torch.where(idle, 0.0, torch.where(action == RANDOM, random_distance, tactics.move_distance))
    return turn, distance, idle


def collided(events: TurnEvents) -> Tensor:
    """``[B, N]`` the robot hit a wall, rammed a robot, or was rammed this turn (HitWall / HitRobot)."""
    n = events.wall_hit.shape[-1]
    victim = events.ram_victim  # [B, N]
    rammed = ((victim[..., :, None] == torch.arange(n, device=victim.device)) & (victim[..., :, None] >= 0)).any(-2)
    return events.wall_hit | (victim >= 0) | rammed


def completed(elapsed: Tensor, idle: Tensor, state: ArenaState, events: TurnEvents, tactics: Tactics) -> Tensor:
    """``[B, N]`` the move (after this turn) is done, collided, or ran out of turns."""
    moved_out = (state.distance_remaining == 0) & (state.body_turn_remaining == 0)
    return torch.where(
        idle,
        elapsed >= tactics.idle_turns,
        moved_out | collided(events) | (elapsed >= tactics.driver_max_turns),
    )
