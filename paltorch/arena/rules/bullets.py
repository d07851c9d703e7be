"""Firing and bullets (RobotPeer.fireBullets / updateGunHeat, BulletPeer.update; spec §6).

Robocode updates bullets one at a time in random order; here all bullets of a battle move at once,
then all are tested against the robots' boxes of the last turn, then the ones still flying against
each other, each with this turn's segment. The differences are order effects only (spec §6.4,
§16): which of two robots a bullet crossing both hits (here: the lower index), whether a bullet
that reaches a robot killed earlier in the same turn flies on (here: it does, in slot order), and
the "not yet updated" segment of the bullet-bullet test.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena import flat
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.constants import (
    BULLET_DAMAGE_EXTRA_PER_POWER,
    BULLET_DAMAGE_EXTRA_THRESHOLD,
    BULLET_DAMAGE_PER_POWER,
    BULLET_HIT_BONUS_PER_POWER,
    BULLET_RADIUS,
    BULLET_SPEED_BASE,
    BULLET_SPEED_PER_POWER,
    DISABLED_ENERGY_THRESHOLD,
    GUN_HEAT_BASE,
    GUN_HEAT_POWER_DIVISOR,
    MAX_BULLET_POWER,
    MIN_BULLET_POWER,
    PI,
    ROBOT_WIDTH,
)
from paltorch.arena.geometry import box_contains, intersects_line


def clamp_power(power: Tensor) -> Tensor:
    """Power limited to ``[0.1, 3]`` (Rules.MIN_BULLET_POWER, MAX_BULLET_POWER)."""
    return torch.clamp(power, MIN_BULLET_POWER, MAX_BULLET_POWER)


def bullet_speed(power: Tensor) -> Tensor:
    """``Rules.getBulletSpeed``: ``20 - 3 clamp(p, 0.1, 3)`` px/turn."""
    return BULLET_SPEED_BASE - BULLET_SPEED_PER_POWER * clamp_power(power)


def bullet_damage(power: Tensor) -> Tensor:
    """``Rules.getBulletDamage``: ``4 p``, plus ``2 (p - 1)`` above ``p = 1``."""
    extra = BULLET_DAMAGE_EXTRA_PER_POWER * (power - BULLET_DAMAGE_EXTRA_THRESHOLD)
    return BULLET_DAMAGE_PER_POWER * power + torch.where(power > BULLET_DAMAGE_EXTRA_THRESHOLD, extra, 0.0)


def bullet_hit_bonus(power: Tensor) -> Tensor:
    """``Rules.getBulletHitBonus``: the shooter regains ``3 p``."""
    return BULLET_HIT_BONUS_PER_POWER * power


def gun_heat(power: Tensor) -> Tensor:
    """``Rules.getGunHeat``: heat a shot adds, ``1 + p / 5``."""
    return GUN_HEAT_BASE + power / GUN_HEAT_POWER_DIVISOR


def fire_power(requested: Tensor, energy: Tensor) -> Tensor:
    """Power of a shot: ``min(energy, clamp(p, 0.1, 3))``; the energy clamp comes last (spec §6.1)."""
    return torch.minimum(energy, clamp_power(requested))


def cool_guns(heat: Tensor, cooling_rate: Tensor) -> Tensor:
    """``RobotPeer.updateGunHeat``: ``max(0, heat - rate)`` every turn (spec §6.3)."""
    return torch.clamp(heat - cooling_rate, min=0.0)


def can_fire(fire: Tensor, gun_heat_now: Tensor, energy: Tensor, alive: Tensor) -> Tensor:
    """A shot leaves only from a living robot with ``gunHeat == 0`` exactly and energy > 0 (spec §6.2)."""
    return fire & alive & (gun_heat_now == 0) & (energy > 0)


def place_bullets(bullet_active: Tensor, shoot: Tensor, bullets_per_robot: int) -> tuple[Tensor, Tensor, Tensor]:
    """First free slot in each shooter's own ring of slots.

    Args:
        bullet_active: ``[B, K]``. shoot: ``[B, N]`` robots whose shot leaves now.

    Returns:
        new ``[B, K]`` bool (slots filled now), slot ``[B, N]`` int64 (-1), overflow ``[B, N]`` bool.
    """
    b, n = shoot.shape
    free = ~bullet_active.view(b, n, bullets_per_robot)  # [B, N, P]
    has_free = free.any(-1)
    first = torch.argmax(free.to(torch.int8), dim=-1)  # [B, N]
    placed = shoot & has_free
    onehot = torch.nn.functional.one_hot(first, bullets_per_robot).bool() & placed[..., None]  # [B, N, P]
    slot = torch.arange(n, device=shoot.device) * bullets_per_robot + first
    return onehot.view(b, n * bullets_per_robot), torch.where(placed, slot, -1), shoot & ~has_free


def move_bullets(x: Tensor, y: Tensor, heading: Tensor, power: Tensor, active: Tensor) -> tuple[Tensor, Tensor]:
    """``BulletPeer.updateMovement``: one step of ``bullet_speed`` along the heading."""
    speed = bullet_speed(power)
    return (
        torch.where(active, x + speed * torch.sin(heading), x),
        torch.where(active, y + speed * torch.cos(heading), y),
    )


def bullets_hit_walls(x: Tensor, y: Tensor, width: Tensor, height: Tensor, active: Tensor) -> Tensor:
    """``BulletPeer.checkWallCollision``: within 3 px of a wall is a miss (spec §6.4)."""
    r = BULLET_RADIUS
    return active & ((x - r <= 0) | (y - r <= 0) | (x + r >= width) | (y + r >= height))


def bullets_hit_robots(
    last_x: Tensor,
    last_y: Tensor,
    x: Tensor,
    y: Tensor,
    owner: Tensor,
    flying: Tensor,
    box_x: Tensor,
    box_y: Tensor,
    targets: Tensor,
) -> Tensor:
    """``BulletPeer.checkRobotCollision``: the robot whose box the bullet's segment touches.

    Only flying bullets whose segment's bounding box overlaps a robot's box go through the exact
    ``intersectsLine`` test (a segment outside that bounding box cannot touch the box).

    Args:
        last_x, last_y, x, y: ``[B, K]`` this turn's segment. owner: ``[B, K]``.
        flying: ``[B, K]`` bullets still flying after the wall test.
        box_x, box_y: ``[B, N]`` boxes of the last turn (stale boxes included, spec §1.4).
        targets: ``[B, N]`` living robots.

    Returns:
        victim ``[B, K]`` int64, -1 for none (lowest index if the segment touches several).
    """
    n = box_x.shape[-1]
    m = flat.nonzero(flying)  # [M] the flying bullets, flat into [B, K]
    battle = flat.rows(m, owner.shape[-1])  # [M]
    sx0, sy0, sx1, sy1 = (flat.take(t, m) for t in (last_x, last_y, x, y))  # [M]
    rbx, rby = box_x.index_select(0, battle), box_y.index_select(0, battle)  # [M, N]
    robot = torch.arange(n, device=x.device)
    near = (
        targets.index_select(0, battle)
        & (flat.take(owner, m)[:, None] != robot)
        & (torch.maximum(sx0, sx1)[:, None] >= rbx)
        & (torch.minimum(sx0, sx1)[:, None] <= rbx + ROBOT_WIDTH)
        & (torch.maximum(sy0, sy1)[:, None] >= rby)
        & (torch.minimum(sy0, sy1)[:, None] <= rby + ROBOT_WIDTH)
    )  # [M, N]
    q = flat.nonzero(near)  # [P] candidate pairs, flat into [M, N]
    bullet = flat.rows(q, n)  # [P] into [M]
    hit = intersects_line(
        flat.take(rbx, q), flat.take(rby, q), *(t.index_select(0, bullet) for t in (sx0, sy0, sx1, sy1))
    )
    touch = flat.put(torch.zeros_like(near), q, hit)
    first = torch.argmax(touch.to(torch.int8), dim=-1)
    return flat.put(torch.full_like(owner, -1), m, torch.where(touch.any(-1), first, -1))


def surviving_hits(victim: Tensor, damage: Tensor, energy: Tensor) -> Tensor:
    """Hits that reach a living robot when bullets are taken in slot order (spec §6.5).

    A robot killed by an earlier bullet of the same turn is no target for the later ones, which
    fly on. ``victim [B, K]``, ``damage [B, K]``, ``energy [B, N]`` at the start of the phase.
    Returns ``[B, K]`` bool.
    """
    n = energy.shape[-1]
    hit = victim >= 0
    bi, ki = hit.nonzero(as_tuple=True)  # [H] hits in (battle, slot) order
    v = victim[bi, ki]
    d = damage[bi, ki]
    order = torch.argsort(bi * n + v, stable=True)  # group by (battle, victim), slots stay in order
    key, d_sorted = (bi * n + v)[order], d[order]
    _, counts = torch.unique_consecutive(key, return_counts=True)
    total = torch.cumsum(d_sorted, 0)
    group_start = torch.repeat_interleave(torch.cumsum(counts, 0) - counts, counts)  # [H]
    dealt_sorted = total - d_sorted - (total[group_start] - d_sorted[group_start])  # exclusive, per group
    dealt = torch.empty_like(d)
    dealt[order] = dealt_sorted
    first_in_group = torch.zeros_like(hit[bi, ki])
    first_in_group[order] = torch.arange(key.numel(), device=key.device) == group_start
    alive_before = first_in_group | (energy[bi, v] - dealt >= DISABLED_ENERGY_THRESHOLD)
    out = torch.zeros_like(hit)
    out[bi, ki] = alive_before
    return out


def hit_by_bullet_bearing(bullet_heading: Tensor, victim_heading: Tensor) -> Tensor:
    """``HitByBulletEvent`` bearing: ``normalRelativeAngle(heading + pi - victim heading)``."""
    return normal_relative_angle(bullet_heading + PI - victim_heading)


def segments_cross(
    x1: Tensor, y1: Tensor, x2: Tensor, y2: Tensor, x3: Tensor, y3: Tensor, x4: Tensor, y4: Tensor
) -> Tensor:
    """``BulletPeer.intersect``: parametric test with both parameters in [0, 1].

    Parallel segments (also collinear, head-on ones) never cross: the division by 0 gives NaN.
    (x1, y1)-(x2, y2) is the other bullet's segment, (x3, y3)-(x4, y4) the updated bullet's.
    """
    dn = (y4 - y3) * (x2 - x1) - (x4 - x3) * (y2 - y1)
    ua = ((x4 - x3) * (y1 - y3) - (y4 - y3) * (x1 - x3)) / dn
    ub = ((x2 - x1) * (y1 - y3) - (y2 - y1) * (x1 - x3)) / dn
    return (ua >= 0) & (ua <= 1) & (ub >= 0) & (ub <= 1)


def bullets_hit_bullets(last_x: Tensor, last_y: Tensor, x: Tensor, y: Tensor, owner: Tensor, flying: Tensor) -> Tensor:
    """``BulletPeer.checkBulletCollision``: bullets of different owners whose segments cross.

    Broad phase: the flying bullets of all battles are sorted by (battle, left end of the segment)
    and each is paired with the following ones while their x ranges overlap; only pairs whose
    segment bounding boxes overlap go through the exact test.

    Args:
        last_x, last_y, x, y: ``[B, K]`` this turn's segments. owner: ``[B, K]``.
        flying: ``[B, K]`` bullets still flying after the wall and robot tests.

    Returns:
        partner ``[B, K]`` int64 slot of the bullet it collided with, -1 (lowest slot if several).
    """
    partner = torch.full_like(owner, -1)
    big = owner.shape[1]
    m = flat.nonzero(flying)  # [M] flat into [B, K]
    if m.numel() < 2:
        return partner
    lx, ly, nx, ny = (flat.take(t, m) for t in (last_x, last_y, x, y))  # [M]
    x0, x1 = torch.minimum(lx, nx), torch.maximum(lx, nx)  # [M]
    y0, y1 = torch.minimum(ly, ny), torch.maximum(ly, ny)
    by_x = torch.argsort(x0, stable=True)  # exact lexicographic order (battle, x0): no batch-wide float key
    order = by_x[torch.argsort(flat.rows(m, big)[by_x], stable=True)]  # [M] by battle, then x
    m, x0, x1, y0, y1 = (t.index_select(0, order) for t in (m, x0, x1, y0, y1))
    bi = flat.rows(m, big)  # [M] battle
    pairs_a, pairs_b = [], []
    for offset in range(1, bi.numel()):  # sweep: ends as soon as no x range reaches `offset` on
        same = (bi[offset:] == bi[:-offset]) & (x0[offset:] <= x1[:-offset])  # [M - offset]
        if not bool(same.any()):
            break
        hit = same & (y0[offset:] <= y1[:-offset]) & (y1[offset:] >= y0[:-offset])
        a = hit.nonzero(as_tuple=True)[0]
        pairs_a.append(a)
        pairs_b.append(a + offset)
    if not pairs_a:
        return partner
    ma, mc = m.index_select(0, torch.cat(pairs_a)), m.index_select(0, torch.cat(pairs_b))  # flat into [B, K]
    ok = flat.take(owner, ma) != flat.take(owner, mc)
    ma, mc = ma[ok], mc[ok]
    seg_a = [flat.take(t, ma) for t in (last_x, last_y, x, y)]
    seg_c = [flat.take(t, mc) for t in (last_x, last_y, x, y)]
    cross = segments_cross(*seg_c, *seg_a) | segments_cross(*seg_a, *seg_c)
    ma, mc = ma[cross], mc[cross]
    best = torch.full_like(owner, big)  # lowest partner slot per bullet
    slots = best.view(-1)
    slots.scatter_reduce_(0, ma, mc % big, reduce="amin")
    slots.scatter_reduce_(0, mc, ma % big, reduce="amin")
    return torch.where(best < big, best, partner)


def hit_report_position(
    last_x: Tensor, last_y: Tensor, x: Tensor, y: Tensor, victim_box_x: Tensor, victim_box_y: Tensor
) -> tuple[Tensor, Tensor]:
    """Where the bullet table shows a bullet that hit a robot: back at its previous position if
    that lies inside the victim's box, else at the new one (spec §6.5, [T:k t=57])."""
    back = box_contains(victim_box_x, victim_box_y, last_x, last_y)
    return torch.where(back, last_x, x), torch.where(back, last_y, y)
