"""Round start: placement, energies and what resets (RobotPeer.initializeRound,
Battle.computeInitialPositions; spec §13).

Robots are placed in index order; a robot with a given start position keeps it unless its box
intersects a robot placed before it, otherwise up to 1000 random tries
``x = 36 + U (W - 72)``, ``y = 36 + U (H - 72)``, ``heading = 2 pi U`` pick the first free spot
(the last try is kept if none is). Random numbers come from the battle's own SPAWN stream.
Unlike Robocode, the test ignores the higher-index robots' boxes left from the previous round.
"""

from __future__ import annotations

import torch
from torch import Tensor

from paltorch.arena import rng
from paltorch.arena.constants import (
    DROID_ENERGY_BONUS,
    INITIAL_GUN_HEAT,
    LEADER_ENERGY_BONUS,
    MAX_TURN_RATE_RADIANS,
    MAX_VELOCITY,
    SPAWN_MARGIN,
    SPAWN_TRIES,
    START_ENERGY,
    STATE_ACTIVE,
    STATE_DEAD,
    TWO_PI,
)
from paltorch.arena.geometry import box_corner, boxes_intersect
from paltorch.arena.state import ArenaState

_TRY_CHUNK = 16  # random tries drawn at once; a full field rarely needs a second chunk


def start_energy(is_leader: Tensor, is_droid: Tensor, dtype: torch.dtype) -> Tensor:
    """``[B, N]`` energy at round start: 100, +100 for a team leader, +20 for a Droid (spec §10.1)."""
    return START_ENERGY + LEADER_ENERGY_BONUS * is_leader.to(dtype) + DROID_ENERGY_BONUS * is_droid.to(dtype)


def _random_spots(state: ArenaState, robots: Tensor, first_try: int, count: int) -> tuple[Tensor, Tensor, Tensor]:
    """``[B, R, count]`` x, y, heading of random tries ``first_try ..`` of the robots ``[R]``."""
    dtype, device = state.x.dtype, state.x.device
    tries = torch.arange(first_try, first_try + count, device=device)  # [C]
    lanes = ((robots[:, None] * SPAWN_TRIES + tries) * 3)[..., None] + torch.arange(3, device=device)  # [R, C, 3]
    u = rng.uniform(state.seed, state.battle_id, rng.SPAWN, state.round, lanes, dtype)  # [B, R, C, 3]
    w, h = state.width[:, None, None], state.height[:, None, None]  # [B, 1, 1]
    x = SPAWN_MARGIN + u[..., 0] * (w - 2 * SPAWN_MARGIN)
    y = SPAWN_MARGIN + u[..., 1] * (h - 2 * SPAWN_MARGIN)
    return x, y, TWO_PI * u[..., 2]


def _place(state: ArenaState, positions: Tensor | None) -> tuple[Tensor, Tensor, Tensor]:
    """``[B, N]`` start x, y, heading for every battle of ``state`` (placement in index order).

    The first ``_TRY_CHUNK`` tries of all robots are drawn at once; later chunks, robot by robot.
    """
    b, n = state.num_battles, state.num_robots
    device = state.x.device
    x = torch.zeros_like(state.x)
    y = torch.zeros_like(state.y)
    heading = torch.zeros_like(state.heading)
    placed = torch.zeros(b, n, dtype=torch.bool, device=device)
    first_x, first_y, first_h = _random_spots(state, torch.arange(n, device=device), 0, _TRY_CHUNK)  # [B, N, C]
    for i in range(n):  # placement is sequential by definition; runs once per round start
        bx, by = box_corner(x), box_corner(y)  # [B, N] boxes placed so far

        def free(cx: Tensor, cy: Tensor, bx: Tensor = bx, by: Tensor = by, placed: Tensor = placed) -> Tensor:
            """``[B, C]``: the spot's box intersects no robot placed so far."""
            hit = boxes_intersect(box_corner(cx)[..., None], box_corner(cy)[..., None], bx[:, None, :], by[:, None, :])
            return ~(hit & placed[:, None, :]).any(-1)

        done = torch.zeros(b, dtype=torch.bool, device=device)
        xi, yi, hi = x[:, i].clone(), y[:, i].clone(), heading[:, i].clone()
        if positions is not None:
            px, py, ph = positions[:, i, 0], positions[:, i, 1], positions[:, i, 2]
            given = ~(torch.isnan(px) | torch.isnan(py))
            ok = given & free(px[:, None], py[:, None])[:, 0]
            xi, yi = torch.where(ok, px, xi), torch.where(ok, py, yi)
            hi = torch.where(ok, torch.where(torch.isnan(ph), first_h[:, i, 0], ph), hi)
            done = ok
        for first in range(0, SPAWN_TRIES, _TRY_CHUNK):
            if first == 0:
                cx, cy, ch = first_x[:, i], first_y[:, i], first_h[:, i]  # [B, C]
            else:
                cx, cy, ch = (
                    t[:, 0] for t in _random_spots(state, torch.tensor([i], device=device), first, _TRY_CHUNK)
                )
            ok = free(cx, cy)
            last = first + _TRY_CHUNK >= SPAWN_TRIES
            pick = torch.argmax(ok.to(torch.int8), dim=-1, keepdim=True)
            pick = torch.where(ok.any(-1, keepdim=True) | (not last), pick, _TRY_CHUNK - 1)
            take = ~done & (ok.any(-1) | last)
            xi = torch.where(take, cx.gather(1, pick)[:, 0], xi)
            yi = torch.where(take, cy.gather(1, pick)[:, 0], yi)
            hi = torch.where(take, ch.gather(1, pick)[:, 0], hi)
            done = done | take
            if bool(done.all()):
                break
        x[:, i], y[:, i], heading[:, i] = xi, yi, hi
        placed[:, i] = state.present[:, i]
    return x, y, heading


def start_round(state: ArenaState, mask: Tensor | None = None, positions: Tensor | None = None) -> ArenaState:
    """Starts a new round in the battles ``mask`` (``[B]`` bool; all if None).

    Resets pose, energy (spec §10.1), gun heat 3.0, velocity, remaining amounts, limits and adjust
    flags, bullets, the round clock and the inactivity counter. Carries over the inactivity energy
    and the over-driving flag (spec §13.4). The round index advances for battles that had played.

    Args:
        state: the arena.
        mask: ``[B]`` battles to restart.
        positions: ``[B, N, 3]`` start x, y (px) and heading (rad) or NaN for random (spec §13.1).
    """
    b = state.num_battles
    device, dtype = state.x.device, state.x.dtype
    if mask is None:
        mask = torch.ones(b, dtype=torch.bool, device=device)
    elif not bool(mask.any()):  # nothing to restart (one host read, outside the per-turn step)
        return state
    played = state.time > 0
    fresh = state.replace(round=torch.where(mask & played, state.round + 1, state.round))
    if bool(mask.all()):  # one host read, outside the per-turn step
        x, y, heading = _place(fresh, positions)
    else:  # place only the restarted battles: each draws from its own stream, so the spots are the same
        idx = mask.nonzero()[:, 0]  # [M]
        sx, sy, sh = _place(fresh.index(idx), None if positions is None else positions[idx])  # [M, N]
        x, y, heading = (t.index_put((idx,), v) for t, v in ((state.x, sx), (state.y, sy), (state.heading, sh)))
    zeros = torch.zeros_like(state.x)
    false = torch.zeros_like(state.alive)
    m = mask[:, None]  # [B, 1]

    def robots(new: Tensor, old: Tensor) -> Tensor:
        return torch.where(m, new, old)

    def battles(new: Tensor, old: Tensor) -> Tensor:
        return torch.where(mask, new, old)

    present = state.present
    k = state.bullet_active.shape[1]
    return fresh.replace(
        x=robots(x, state.x),
        y=robots(y, state.y),
        heading=robots(heading, state.heading),
        gun_heading=robots(heading, state.gun_heading),
        radar_heading=robots(heading, state.radar_heading),
        velocity=robots(zeros, state.velocity),
        energy=robots(torch.where(present, start_energy(state.is_leader, state.is_droid, dtype), 0.0), state.energy),
        gun_heat=robots(torch.full_like(zeros, INITIAL_GUN_HEAT), state.gun_heat),
        box_x=robots(box_corner(x), state.box_x),
        box_y=robots(box_corner(y), state.box_y),
        distance_remaining=robots(zeros, state.distance_remaining),
        body_turn_remaining=robots(zeros, state.body_turn_remaining),
        gun_turn_remaining=robots(zeros, state.gun_turn_remaining),
        radar_turn_remaining=robots(zeros, state.radar_turn_remaining),
        max_velocity=robots(torch.full_like(zeros, MAX_VELOCITY), state.max_velocity),
        max_turn_rate=robots(torch.full_like(zeros, MAX_TURN_RATE_RADIANS), state.max_turn_rate),
        adjust_gun_for_body=robots(false, state.adjust_gun_for_body),
        adjust_radar_for_gun=robots(false, state.adjust_radar_for_gun),
        adjust_radar_for_body=robots(false, state.adjust_radar_for_body),
        in_collision=robots(false, state.in_collision),
        alive=robots(present, state.alive),
        robot_state=robots(torch.where(present, STATE_ACTIVE, STATE_DEAD), state.robot_state),
        bullet_active=torch.where(m.expand(b, k), False, state.bullet_active),
        time=battles(torch.zeros_like(state.time), state.time),
        inactive_turn_count=battles(torch.zeros_like(state.time), state.inactive_turn_count),
        round_over=battles(torch.zeros_like(state.round_over), state.round_over),
        decided_turn=battles(torch.full_like(state.decided_turn, -1), state.decided_turn),
    )
