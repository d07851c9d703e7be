"""This turn's bullet hits per victim, as one pass over the bullet slots; twin of ``paltorch.robots.hits``.

The torch module reduces ``[B, K]`` slots onto ``[B, N]`` robots with a scatter (``amax``) and
its callers then keep the old value where a robot was not hit (``torch.where``). Here one pass
over the slots in index order writes straight into the caller's ``[B, N]`` row, which gives the
same numbers: "the largest damage" is a running maximum, and "the highest slot that counts" is
the last slot written in increasing order.
"""

from __future__ import annotations

from paltorch.compiled.arena.jit import jit


@jit
def largest_damage(b: int, victim, damage, out) -> None:
    """``out[b, v]`` = the largest damage robot v took this turn, for every robot v hit this turn
    (``torch.where(was_hit, hits.largest_damage(...), out)``); robots not hit keep their value.

    Args:
        victim: ``[B, K]`` int64 ``TurnEvents.bullet_victim``. damage: ``[B, K]`` ``bullet_damage`` (>= 0).
        out: ``[B, N]`` float, written in place.
    """
    k_slots = victim.shape[1]
    for k in range(k_slots):  # the scatter's starting value 0.0 for every robot hit this turn
        v = victim[b, k]
        if v >= 0:
            out[b, v] = 0.0
    for k in range(k_slots):
        v = victim[b, k]
        if v >= 0 and damage[b, k] > out[b, v]:
            out[b, v] = damage[b, k]


@jit
def last_slot(b: int, victim, owner, damage, min_damage: float, team, out) -> None:
    """``out[b, v]`` = the shooter of the highest slot whose bullet hit robot v this turn, came from
    an enemy and did at least ``min_damage`` (``owner[hits.last_slot(victim, counts)]`` kept where
    it is >= 0); robots without such a hit keep their value.

    Args:
        victim, owner: ``[B, K]`` int64 ``bullet_victim`` / ``bullet_owner``. damage: ``[B, K]``.
        min_damage: -inf counts every enemy bullet. team: ``[B, N]`` int64. out: ``[B, N]`` int64.
    """
    for k in range(victim.shape[1]):
        v = victim[b, k]
        if v >= 0 and team[b, owner[b, k]] != team[b, v] and damage[b, k] >= min_damage:
            out[b, v] = owner[b, k]
