"""Commander (Table 3) of one robot, scalar; twin of ``paltorch.robots.roles.commander``.

Same numbers as the torch functions. What differs: the functions take one robot ``(b, i)`` and
the arrays they read (see ``compiled.robots.perception`` for why, and for the names), and are
evaluated only where their result is used (``choose_target`` for a starting commander action,
the lock's bearing only when the radar is locked).
"""

from __future__ import annotations

import numpy as np

from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.jit import jit
from paltorch.compiled.robots.perception import ENEMIES, closest
from paltorch.robots.roles.commander import (
    HELP_ATTACKER,
    LAST_SHOOTER,
    LOCKS_RADAR,
    NUM_ACTIONS,
    RADAR_SWEEP,
    TEAMMATES_TARGET,
)

_LOCKS_RADAR = np.array(LOCKS_RADAR, dtype=np.bool_)  # [NUM_ACTIONS] radar lock per action
_KEY_COUNT_SCALE = 2**48  # most_named_target's key: count * 2**48 + latest time
assert _LOCKS_RADAR.shape == (NUM_ACTIONS,)


@jit
def locks_radar(action: int) -> bool:
    """``LOCKS_RADAR[action]``: Table 3 "radar lock" (True) or "radar sweep" (False)."""
    return _LOCKS_RADAR[action]


@jit
def _known_alive(b: int, i: int, candidate: int, known) -> bool:
    """``_known_alive``: the candidate id is a robot observer i tracks now (tracks of the dead are dropped)."""
    return candidate >= 0 and known[b, i, candidate]


@jit
def most_named_target(b: int, i: int, team, alive, named_target, named_time) -> int:
    """``most_named_target``: the id most often named in the living teammates' latest target broadcasts
    to robot i, ties to the most recently received, then to the lowest id; -1 if none was named."""
    n = team.shape[1]
    best = -1
    best_key = -1
    for target in range(n):
        count = 0
        latest = 0
        for j in range(n):
            mate = j != i and team[b, j] == team[b, i]  # relations
            if named_target[b, i, j] == target and mate and alive[b, j]:
                if count == 0 or named_time[b, i, j] > latest:
                    latest = named_time[b, i, j]
                count += 1
        if count > 0:
            key = count * _KEY_COUNT_SCALE + latest
            if key > best_key:  # argmax: the first of equal keys
                best = target
                best_key = key
    return best


@jit
def choose_target(
    b: int, i: int, action: int, x, y, team, alive, known, px, py, urgent_attacker, last_shooter, named_target,
    named_time,
) -> int:  # fmt: skip
    """``choose_target``: the target a starting commander action of robot i picks; an unknown or dead
    choice falls back to the closest known enemy (-1 with none known).

    ``urgent_attacker, last_shooter [B, N]``, ``named_target, named_time [B, N, N]``: the perception's.
    """
    if action == HELP_ATTACKER:
        wanted = urgent_attacker[b, i]
    elif action == LAST_SHOOTER:
        wanted = last_shooter[b, i]
    elif action == TEAMMATES_TARGET:
        wanted = most_named_target(b, i, team, alive, named_target, named_time)
    else:  # CLOSEST_ENEMY
        wanted = -1
    if _known_alive(b, i, wanted, known):
        return wanted
    return closest(b, i, x, y, team, known, px, py, ENEMIES)


@jit
def radar_turn(b: int, i: int, target: int, lock: bool, x, y, radar_heading, known, px, py, lock_factor: float):
    """``radar_turn``: lock overshoots the target's last known bearing by ``lock_factor``
    (``Tactics.radar_lock_factor``); sweep, or lock with no known target, turns for ever."""
    if not (lock and _known_alive(b, i, target, known)):
        return RADAR_SWEEP
    bearing = fdlibm.atan2(px[b, i, target] - x[b, i], py[b, i, target] - y[b, i])  # Robocode's atan2(dx, dy)
    return lock_factor * normal_relative_angle(bearing - radar_heading[b, i])


@jit
def completed(b: int, elapsed: int, target: int, alive, commander_turns: int) -> bool:
    """``completed``: the action has run ``commander_turns`` turns, or its target is dead."""
    target_dead = target >= 0 and not alive[b, target]
    return elapsed >= commander_turns or target_dead
