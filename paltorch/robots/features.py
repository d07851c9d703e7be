"""What a real Robocode robot knows at a turn, as one float vector per robot (``env.observation=features``).

The Table 2 index (``perception.table2_state``) compresses a robot's knowledge into 72 states for
the paper's tables; a network can learn from more. ``robot_features`` gives every robot the
quantities a Robocode ``TeamRobot`` reads through its own API at that turn, and nothing else:

- its own pose and gun (``getX``/``getY`` as distances to the four walls, ``getHeadingRadians``,
  ``getVelocity``, ``getEnergy``, ``getGunHeat``, ``getGunHeadingRadians``,
  ``getRadarHeadingRadians``), the damage and the shooter of the last bullet that hit it
  (``HitByBulletEvent``);
- its radar tracks of every other robot (``ScannedRobotEvent``: position relative to its own,
  distance, energy, heading, velocity, and the age of the scan), dropped when that robot dies
  (``RobotDeathEvent``, which Robocode sends to every robot);
- its teammates' last messages (``MessageEvent``; ``docs/guide.md``, the [A] comms keys): the target each teammate
  named, the attacker named in the last cry for help, and their ages.

Each part comes from ``Perception`` (the robot's own knowledge, observer ``i``) or from the
robot's own row of ``ArenaState``, never from another robot's state, so an enemy that the robot
has not scanned changes no feature (``tests/robots/test_features.py``). Both engines keep the same
``Perception`` (the compiled one in arrays of the same fields), so one function serves both.

Others are ordered relative to the observer: its ``R - 1`` teammates in slot order, then the ``R``
enemies in slot order (team 0 holds robots ``0..R-1``, team 1 ``R..2R-1``; ``robots.lineup``).
Scales are Robocode's own numbers (``paltorch.arena.constants``), so features lie in about
``[-1, 1]``; ages are clipped at ``AGE_SCALE`` turns.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

from paltorch.arena.constants import (
    BULLET_DAMAGE_EXTRA_PER_POWER,
    BULLET_DAMAGE_EXTRA_THRESHOLD,
    BULLET_DAMAGE_PER_POWER,
    INITIAL_GUN_HEAT,
    MAX_BULLET_POWER,
    MAX_VELOCITY,
    START_ENERGY,
)
from paltorch.arena.state import ArenaState
from paltorch.robots.perception import Perception

ENERGY_SCALE = START_ENERGY  # a robot's start energy (a leader's is twice that)
AGE_SCALE = 100.0  # turns: the age of a scan or a message, clipped at 1
MAX_DAMAGE = BULLET_DAMAGE_PER_POWER * MAX_BULLET_POWER + BULLET_DAMAGE_EXTRA_PER_POWER * (
    MAX_BULLET_POWER - BULLET_DAMAGE_EXTRA_THRESHOLD
)  # 16, the damage of a power-3 bullet (Rules.getBulletDamage)

SELF_FEATURES = (
    "wall_left", "wall_right", "wall_bottom", "wall_top",  # distance to each wall / the field's size
    "sin_heading", "cos_heading", "velocity", "energy", "gun_heat",
    "sin_gun_heading", "cos_gun_heading", "sin_radar_heading", "cos_radar_heading",
    "last_damage", "help_age", "target_message_age",
)  # fmt: skip
TRACK_FEATURES = ("known", "dx", "dy", "distance", "energy", "sin_heading", "cos_heading", "velocity", "age")
MESSAGE_FEATURES = ("message_age",)  # per teammate, after the one-hot of the enemy it named


def feature_names(robots_per_team: int) -> tuple[str, ...]:
    """The names of the ``num_features(R)`` entries of a robot's vector, in order."""
    r = robots_per_team
    names = list(SELF_FEATURES)
    names += [f"last_shooter_enemy{e}" for e in range(r)] + [f"help_attacker_enemy{e}" for e in range(r)]
    others = [f"mate{m}" for m in range(r - 1)] + [f"enemy{e}" for e in range(r)]
    names += [f"{o}_{f}" for o in others for f in TRACK_FEATURES]
    names += [f"mate{m}_{f}" for m in range(r - 1) for f in (*(f"named_enemy{e}" for e in range(r)), *MESSAGE_FEATURES)]
    return tuple(names)


def num_features(robots_per_team: int) -> int:
    """F, the length of a robot's feature vector (131 for the paper's R = 5)."""
    return len(feature_names(robots_per_team))


def others_index(robots_per_team: int, device=None) -> tuple[Tensor, Tensor]:
    """``[N, N-1]`` the other robots of each observer (teammates, then enemies, in slot order), and
    ``[N, R]`` its enemies in slot order."""
    r = robots_per_team
    n = 2 * r
    mates = [[j for j in range(n) if j // r == i // r and j != i] for i in range(n)]
    enemies = [[j for j in range(n) if j // r != i // r] for i in range(n)]
    others = torch.tensor([m + e for m, e in zip(mates, enemies, strict=True)], dtype=torch.int64, device=device)
    return others, torch.tensor(enemies, dtype=torch.int64, device=device)


def _age(time: Tensor, then: Tensor, dtype: torch.dtype) -> Tensor:
    """Turns since ``then`` (``[B, ...]`` int64) at ``time`` (broadcast), / AGE_SCALE, clipped to [0, 1]."""
    return ((time - then).to(dtype) / AGE_SCALE).clamp(0.0, 1.0)


def _enemy_one_hot(robot: Tensor, enemies: Tensor) -> Tensor:
    """``[B, N, ...]`` robot ids (-1: none) -> ``[B, N, ..., R]`` one-hot over the observer's enemies."""
    extra = robot.dim() - 2
    e = enemies.view(1, enemies.shape[0], *([1] * extra), enemies.shape[1])  # [1, N, 1.., R]
    return robot[..., None] == e


def robot_features(p: Perception, state: ArenaState, width: float, height: float) -> Tensor:
    """``[B, N, F]`` float32 feature vector of every robot (see the module docstring; ``feature_names``).

    ``p``: the robots' perception after the turn, ``state``: the arena after it, ``width`` /
    ``height``: the battlefield's size in px.
    """
    b, n = state.x.shape
    r = n // 2
    dt = state.x.dtype
    others, enemies = others_index(r, state.x.device)  # [N, N-1], [N, R]
    t = state.time[:, None]  # [B, 1]
    own = [
        state.x / width,
        (width - state.x) / width,
        state.y / height,
        (height - state.y) / height,
        torch.sin(state.heading),
        torch.cos(state.heading),
        state.velocity / MAX_VELOCITY,
        state.energy / ENERGY_SCALE,
        state.gun_heat / INITIAL_GUN_HEAT,
        torch.sin(state.gun_heading),
        torch.cos(state.gun_heading),
        torch.sin(state.radar_heading),
        torch.cos(state.radar_heading),
        p.last_damage / MAX_DAMAGE,
        _age(t, p.urgent_time, dt),
        _age(t, p.normal_time, dt),
    ]  # fmt: skip  each [B, N]
    own_part = torch.stack(own, dim=-1)  # [B, N, 16]
    shooter = _enemy_one_hot(p.last_shooter, enemies).to(dt)  # [B, N, R]
    attacker = _enemy_one_hot(p.urgent_attacker, enemies).to(dt)  # [B, N, R]
    idx = others.expand(b, n, n - 1)  # [B, N, N-1]
    pick = lambda v: torch.gather(v, 2, idx)  # noqa: E731  [B, N, N] -> [B, N, N-1] of the observer's others
    known = pick(p.known)  # [B, N, N-1]
    dx, dy = pick(p.x) - state.x[..., None], pick(p.y) - state.y[..., None]
    diagonal = math.hypot(width, height)
    track = torch.stack(
        [
            known.to(dt),
            dx / width,
            dy / height,
            torch.sqrt(dx * dx + dy * dy) / diagonal,
            pick(p.energy) / ENERGY_SCALE,
            torch.sin(pick(p.heading)),
            torch.cos(pick(p.heading)),
            pick(p.velocity) / MAX_VELOCITY,
        ],
        dim=-1,
    )  # fmt: skip  [B, N, N-1, 8]
    track = torch.where(known[..., None], track, 0.0)  # an unknown robot: zeros (and age 1)
    age = torch.where(known, _age(t[..., None], pick(p.seen_time), dt), 1.0)[..., None]  # [B, N, N-1, 1]
    tracks = torch.cat([track, age], dim=-1).reshape(b, n, -1)  # [B, N, (N-1) * 9]
    mates = others[:, : r - 1].expand(b, n, r - 1)  # [B, N, R-1]
    named = torch.gather(p.named_target, 2, mates)  # [B, N, R-1] the enemy each teammate named, -1
    named_hot = _enemy_one_hot(named, enemies).to(dt)  # [B, N, R-1, R]
    named_age = torch.where(named >= 0, _age(t[..., None], torch.gather(p.named_time, 2, mates), dt), 1.0)
    messages = torch.cat([named_hot, named_age[..., None]], dim=-1).reshape(b, n, -1)  # [B, N, (R-1)(R+1)]
    return torch.cat([own_part, shooter, attacker, tracks, messages], dim=-1).to(torch.float32)
