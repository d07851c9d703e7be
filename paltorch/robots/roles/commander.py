"""Commander (Table 3): picks the robot's target and radar mode (DESIGN §3.4).

Actions: 0 the attacker named in the latest help message, 1 the closest known enemy, 2 the last
enemy whose bullet hit this robot, 3 the target most often named by the teammates' latest
broadcasts (ties to the most recent). An unknown or dead choice falls back to the closest known
enemy; with no enemy known there is no target (-1). Actions 0 and 3 lock the radar on the target,
1 and 2 sweep. An action completes after ``Tactics.commander_turns`` turns or when its target dies.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.state import ArenaState
from paltorch.robots.perception import Perception, closest, relations
from paltorch.robots.tactics import Tactics

NUM_ACTIONS = 4
HELP_ATTACKER, CLOSEST_ENEMY, LAST_SHOOTER, TEAMMATES_TARGET = range(NUM_ACTIONS)
LOCKS_RADAR = (True, False, False, True)  # Table 3 "radar lock" / "radar sweep"
RADAR_SWEEP = float("inf")  # setTurnRadarRight(inf): turn at 45 deg/turn for ever


def _known_alive(p: Perception, candidate: Tensor) -> Tensor:
    """``[B, N]`` the candidate id is a robot the observer tracks now (tracks of the dead are dropped)."""
    return (candidate >= 0) & torch.gather(p.known, -1, candidate.clamp(min=0)[..., None]).squeeze(-1)


def most_named_target(p: Perception, state: ArenaState) -> Tensor:
    """``[B, N]`` the id most often named in the living teammates' latest target broadcasts, ties to the
    most recently received; -1 if none was named."""
    _, mate = relations(state.team)
    named = p.named_target  # [B, N(observer), N(sender)]
    valid = (named >= 0) & mate & state.alive[..., None, :]
    target = named.clamp(min=0)  # scattered by sender onto the target axis: [B, N, N(target)]
    count = torch.zeros_like(named).scatter_add_(-1, target, valid.to(named.dtype))
    never = torch.iinfo(torch.int64).min
    latest = torch.full_like(named, never).scatter_reduce_(
        -1, target, torch.where(valid, p.named_time, never), "amax", include_self=True
    )
    # rank by count, then by time: both fit one int64 key (round times are in [0, 2**40), counts < 256)
    key = torch.where(count > 0, count * 2**48 + latest, -1)
    return torch.where(count.amax(-1) > 0, key.argmax(-1), -1)


def choose_target(action: Tensor, p: Perception, state: ArenaState) -> Tensor:
    """``[B, N]`` int64 target picked by a starting commander action ``[B, N]``."""
    enemy, _ = relations(state.team)
    nearest = closest(p, state, enemy)
    wanted = torch.where(
        action == HELP_ATTACKER,
        p.urgent_attacker,
        torch.where(
            action == LAST_SHOOTER,
            p.last_shooter,
            torch.where(action == TEAMMATES_TARGET, most_named_target(p, state), nearest),
        ),
    )
    return torch.where(_known_alive(p, wanted), wanted, nearest)


def radar_turn(target: Tensor, lock: Tensor, p: Perception, state: ArenaState, tactics: Tactics) -> Tensor:
    """``[B, N]`` radar turn for this turn: lock overshoots the target's last known bearing by
    ``radar_lock_factor``; sweep (or lock with no known target) turns for ever."""
    tx = torch.gather(p.x, -1, target.clamp(min=0)[..., None]).squeeze(-1)
    ty = torch.gather(p.y, -1, target.clamp(min=0)[..., None]).squeeze(-1)
    bearing = mathfn.atan2(tx - state.x, ty - state.y)  # absolute, Robocode's atan2(dx, dy)
    locked = lock & _known_alive(p, target)
    return torch.where(
        locked, tactics.radar_lock_factor * normal_relative_angle(bearing - state.radar_heading), RADAR_SWEEP
    )


def completed(elapsed: Tensor, target: Tensor, alive: Tensor, tactics: Tactics) -> Tensor:
    """``[B, N]`` the action has run ``commander_turns`` turns, or its target is dead (``alive [B, N]``)."""
    target_dead = (target >= 0) & ~torch.gather(alive, -1, target.clamp(min=0))
    return (elapsed >= tactics.commander_turns) | target_dead
