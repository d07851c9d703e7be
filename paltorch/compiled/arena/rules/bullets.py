"""Firing and bullets, scalar; twin of ``paltorch.arena.rules.bullets`` (RobotPeer.fireBullets /
updateGunHeat, BulletPeer.update; spec §6).

Bullets are updated one at a time in slot order (Robocode: a random order), each completely: move,
wall, robots, other bullets. So, unlike the torch engine, a bullet crossing two robots hits the
first living one in index order, a robot killed by an earlier bullet of the turn is no target for
later ones (they test the robots behind it), and the bullet-bullet test takes the other bullet's
latest segment: this turn's if it was already updated, last turn's if not, none (Robocode's
degenerate (0,0)-(0,0), which never crosses) for a bullet fired this turn and not yet updated.
"""

from __future__ import annotations

import math

from paltorch.arena.constants import (
    BULLET_DAMAGE_EXTRA_PER_POWER,
    BULLET_DAMAGE_EXTRA_THRESHOLD,
    BULLET_DAMAGE_PER_POWER,
    BULLET_HIT_BONUS_PER_POWER,
    BULLET_RADIUS,
    BULLET_SPEED_BASE,
    BULLET_SPEED_PER_POWER,
    GUN_HEAT_BASE,
    GUN_HEAT_POWER_DIVISOR,
    MAX_BULLET_POWER,
    MIN_BULLET_POWER,
    PI,
    ROBOT_WIDTH,
)
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.geometry import box_contains, intersects_line
from paltorch.compiled.arena.jit import jit, jit_inline


@jit
def clamp_power(power: float) -> float:
    """Power limited to ``[0.1, 3]`` (Rules.MIN_BULLET_POWER, MAX_BULLET_POWER)."""
    if power < MIN_BULLET_POWER:
        return MIN_BULLET_POWER
    if power > MAX_BULLET_POWER:
        return MAX_BULLET_POWER
    return power


@jit
def bullet_speed(power: float) -> float:
    """``Rules.getBulletSpeed``: ``20 - 3 clamp(p, 0.1, 3)`` px/turn."""
    return BULLET_SPEED_BASE - BULLET_SPEED_PER_POWER * clamp_power(power)


@jit
def bullet_damage(power: float) -> float:
    """``Rules.getBulletDamage``: ``4 p``, plus ``2 (p - 1)`` above ``p = 1``."""
    extra = BULLET_DAMAGE_EXTRA_PER_POWER * (power - BULLET_DAMAGE_EXTRA_THRESHOLD)
    return BULLET_DAMAGE_PER_POWER * power + (extra if power > BULLET_DAMAGE_EXTRA_THRESHOLD else 0.0)


@jit
def bullet_hit_bonus(power: float) -> float:
    """``Rules.getBulletHitBonus``: the shooter regains ``3 p``."""
    return BULLET_HIT_BONUS_PER_POWER * power


@jit
def gun_heat(power: float) -> float:
    """``Rules.getGunHeat``: heat a shot adds, ``1 + p / 5``."""
    return GUN_HEAT_BASE + power / GUN_HEAT_POWER_DIVISOR


@jit
def fire_power(requested: float, energy: float) -> float:
    """Power of a shot: ``min(energy, clamp(p, 0.1, 3))``; the energy clamp comes last (spec §6.1)."""
    p = clamp_power(requested)
    return energy if energy <= p else p


@jit
def cool_guns(heat: float, cooling_rate: float) -> float:
    """``RobotPeer.updateGunHeat``: ``max(0, heat - rate)`` every turn (spec §6.3)."""
    h = heat - cooling_rate
    return h if h >= 0.0 else 0.0


@jit
def can_fire(fire: bool, gun_heat_now: float, energy: float, alive: bool) -> bool:
    """A shot leaves only from a living robot with ``gunHeat == 0`` exactly and energy > 0 (spec §6.2)."""
    return fire and alive and (gun_heat_now == 0) and (energy > 0)


@jit_inline
def place_bullets(b: int, active, robot: int, per_robot: int) -> int:
    """The first free slot of ``robot``'s own ring of slots in ``active [B, K]``, or -1 (overflow)."""
    for p in range(per_robot):
        k = robot * per_robot + p
        if not active[b, k]:
            return k
    return -1


@jit
def move_bullets(x: float, y: float, heading: float, power: float) -> tuple[float, float]:
    """``BulletPeer.updateMovement``: one step of ``bullet_speed`` along the heading."""
    speed = bullet_speed(power)
    return x + speed * math.sin(heading), y + speed * math.cos(heading)


@jit
def bullets_hit_walls(x: float, y: float, width: float, height: float) -> bool:
    """``BulletPeer.checkWallCollision``: within 3 px of a wall is a miss (spec §6.4)."""
    r = BULLET_RADIUS
    return (x - r <= 0) or (y - r <= 0) or (x + r >= width) or (y + r >= height)


@jit_inline
def bullets_hit_robots(b: int, st, k: int) -> int:
    """``BulletPeer.checkRobotCollision`` of bullet ``k``: the first living robot (index order), not
    its owner, whose box (as it is now: the robots have not moved yet) the segment touches; -1.

    The segment is ``bullet_last_* -> bullet_*``; only robots whose box the segment's bounding box
    reaches go through the exact ``intersectsLine`` (the torch engine's broad phase, exact).
    """
    x0, y0, x1, y1 = st.bullet_last_x[b, k], st.bullet_last_y[b, k], st.bullet_x[b, k], st.bullet_y[b, k]
    lo_x, hi_x = (x0, x1) if x0 < x1 else (x1, x0)
    lo_y, hi_y = (y0, y1) if y0 < y1 else (y1, y0)
    owner = st.bullet_owner[b, k]
    for j in range(st.x.shape[1]):
        if j == owner or not st.alive[b, j]:
            continue
        bx, by = st.box_x[b, j], st.box_y[b, j]
        if hi_x >= bx and lo_x <= bx + ROBOT_WIDTH and hi_y >= by and lo_y <= by + ROBOT_WIDTH:
            if intersects_line(bx, by, x0, y0, x1, y1):
                return j
    return -1


@jit
def hit_by_bullet_bearing(bullet_heading: float, victim_heading: float) -> float:
    """``HitByBulletEvent`` bearing: ``normalRelativeAngle(heading + pi - victim heading)``."""
    return normal_relative_angle(bullet_heading + PI - victim_heading)


@jit
def segments_cross(x1: float, y1: float, x2: float, y2: float, x3: float, y3: float, x4: float, y4: float) -> bool:
    """``BulletPeer.intersect``: parametric test with both parameters in [0, 1].

    Parallel segments (also collinear, head-on ones) never cross: the division by 0 gives NaN.
    (x1, y1)-(x2, y2) is the other bullet's segment, (x3, y3)-(x4, y4) the updated bullet's.
    """
    dn = (y4 - y3) * (x2 - x1) - (x4 - x3) * (y2 - y1)
    ua = ((x4 - x3) * (y1 - y3) - (y4 - y3) * (x1 - x3)) / dn
    ub = ((x2 - x1) * (y1 - y3) - (y2 - y1) * (x1 - x3)) / dn
    return (ua >= 0) and (ua <= 1) and (ub >= 0) and (ub <= 1)


@jit_inline
def bullets_hit_bullets(b: int, st, k: int, fresh, live, live_count: int) -> int:
    """``BulletPeer.checkBulletCollision`` of the just-updated bullet ``k``: the first active bullet of
    another owner (slot order) whose latest segment crosses k's; -1.

    The other bullet's segment is ``bullet_last_* -> bullet_*`` as they are now (this turn's if it
    was updated already, last turn's if not); ``fresh [B, K]`` marks bullets fired this turn and not
    yet updated, whose segment is Robocode's degenerate (0,0)-(0,0), which crosses nothing. The
    segments' bounding boxes are compared first (the torch engine's broad phase). Only the slots of
    ``live [B, K]`` (the first ``live_count``, ascending: every slot active when step 2 started)
    are visited; no other slot can be active.
    """
    x3, y3, x4, y4 = st.bullet_last_x[b, k], st.bullet_last_y[b, k], st.bullet_x[b, k], st.bullet_y[b, k]
    lo_x, hi_x = (x3, x4) if x3 < x4 else (x4, x3)
    lo_y, hi_y = (y3, y4) if y3 < y4 else (y4, y3)
    owner = st.bullet_owner[b, k]
    for idx in range(live_count):
        m = live[b, idx]
        if m == k or not st.bullet_active[b, m] or fresh[b, m] or st.bullet_owner[b, m] == owner:
            continue
        x1, y1, x2, y2 = st.bullet_last_x[b, m], st.bullet_last_y[b, m], st.bullet_x[b, m], st.bullet_y[b, m]
        m_lo_x, m_hi_x = (x1, x2) if x1 < x2 else (x2, x1)
        m_lo_y, m_hi_y = (y1, y2) if y1 < y2 else (y2, y1)
        if m_lo_x <= hi_x and lo_x <= m_hi_x and m_lo_y <= hi_y and lo_y <= m_hi_y:
            if segments_cross(x1, y1, x2, y2, x3, y3, x4, y4):
                return m
    return -1


@jit
def hit_report_position(
    last_x: float, last_y: float, x: float, y: float, victim_box_x: float, victim_box_y: float
) -> tuple[float, float]:
    """Where the bullet table shows a bullet that hit a robot: back at its previous position if
    that lies inside the victim's box, else at the new one (spec §6.5, [T:k t=57])."""
    if box_contains(victim_box_x, victim_box_y, last_x, last_y):
        return last_x, last_y
    return x, y
