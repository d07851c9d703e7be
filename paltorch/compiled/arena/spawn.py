"""Round start of one battle, scalar; twin of ``paltorch.arena.spawn`` (RobotPeer.initializeRound,
Battle.computeInitialPositions; spec §13).

Robots are placed in index order; a robot with a given start position keeps it unless its box
intersects a robot placed before it, otherwise up to 1000 random tries ``x = 36 + U (W - 72)``,
``y = 36 + U (H - 72)``, ``heading = 2 pi U`` from the battle's SPAWN stream (lane
``(robot * 1000 + try) * 3 + k``, counter = the new round index) pick the first free spot; the
last try is kept if none is. As in the torch engine, the test ignores the higher-index robots'
boxes left from the previous round (Robocode tests them, spec §13.1).

Difference from the torch engine: the torch code draws the tries in chunks of 16, so when all
1000 tries fail it goes on to tries 1000..1007 and keeps try 1007; here try 999 is kept, as in
Robocode. The two agree whenever one of the first 992 tries is free.
"""

from __future__ import annotations

import math

import numpy as np
from torch import Tensor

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
from paltorch.arena.state import ArenaState
from paltorch.compiled import layout
from paltorch.compiled.arena import rng
from paltorch.compiled.arena.geometry import box_corner, boxes_intersect
from paltorch.compiled.arena.jit import jit, jit_inline, jit_nogil, over_battles


@jit
def start_energy(is_leader: bool, is_droid: bool) -> float:
    """Energy at round start: 100, +100 for a team leader, +20 for a Droid (spec §10.1)."""
    return (
        START_ENERGY
        + LEADER_ENERGY_BONUS * (1.0 if is_leader else 0.0)
        + DROID_ENERGY_BONUS * (1.0 if is_droid else 0.0)
    )


@jit_inline
def _free(b: int, st, robot: int, bx: float, by: float) -> bool:
    """The box with corner (bx, by) intersects no present robot placed before ``robot``."""
    for j in range(robot):
        if st.present[b, j] and boxes_intersect(bx, by, st.box_x[b, j], st.box_y[b, j]):
            return False
    return True


@jit
def _random_spot(key: int, width: float, height: float, robot: int, attempt: int) -> tuple[float, float, float]:
    """x, y, heading of random try ``attempt`` of ``robot`` under the SPAWN key of the round."""
    lane = (robot * SPAWN_TRIES + attempt) * 3
    x = SPAWN_MARGIN + rng.uniform_of_key(key, lane) * (width - 2 * SPAWN_MARGIN)
    y = SPAWN_MARGIN + rng.uniform_of_key(key, lane + 1) * (height - 2 * SPAWN_MARGIN)
    return x, y, TWO_PI * rng.uniform_of_key(key, lane + 2)


@jit_inline
def _place(b: int, st, positions, use_positions: bool) -> None:
    """Start x, y, heading and box of every robot of battle ``b``, in index order (spec §13.1-13.2)."""
    width, height = st.width[b], st.height[b]
    key = rng.stream_key(st.seed[b], st.battle_id[b], rng.SPAWN, st.round[b])
    for i in range(st.x.shape[1]):
        done = False
        x = y = heading = 0.0
        if use_positions:
            px, py, ph = positions[b, i, 0], positions[b, i, 1], positions[b, i, 2]
            if not (math.isnan(px) or math.isnan(py)) and _free(b, st, i, box_corner(px), box_corner(py)):
                x, y, heading = px, py, ph
                if math.isnan(ph):
                    heading = _random_spot(key, width, height, i, 0)[2]
                done = True
        if not done:
            for attempt in range(SPAWN_TRIES):
                x, y, heading = _random_spot(key, width, height, i, attempt)
                if _free(b, st, i, box_corner(x), box_corner(y)):
                    break
        st.x[b, i], st.y[b, i], st.heading[b, i] = x, y, heading
        st.box_x[b, i], st.box_y[b, i] = box_corner(x), box_corner(y)


@jit_inline
def start_round(b: int, st, positions, use_positions: bool) -> None:
    """``paltorch.arena.spawn.start_round`` for battle ``b``: a new round, in place.

    Resets pose, energy (spec §10.1), gun heat 3.0, velocity, remaining amounts, limits and adjust
    flags, bullets, the round clock and the inactivity counter; carries over the inactivity energy
    and the over-driving flag (spec §13.4). The round index advances if the battle had played.

    Args:
        positions: ``[B, N, 3]`` start x, y (px) and heading (rad), NaN for random (spec §13.1).
        use_positions: read ``positions`` (else every robot is placed at random).
    """
    if st.time[b] > 0:
        st.round[b] += 1
    _place(b, st, positions, use_positions)
    for i in range(st.x.shape[1]):
        present = st.present[b, i]
        st.gun_heading[b, i] = st.heading[b, i]
        st.radar_heading[b, i] = st.heading[b, i]
        st.velocity[b, i] = 0.0
        st.energy[b, i] = start_energy(st.is_leader[b, i], st.is_droid[b, i]) if present else 0.0
        st.gun_heat[b, i] = INITIAL_GUN_HEAT
        st.distance_remaining[b, i] = 0.0
        st.body_turn_remaining[b, i] = 0.0
        st.gun_turn_remaining[b, i] = 0.0
        st.radar_turn_remaining[b, i] = 0.0
        st.max_velocity[b, i] = MAX_VELOCITY
        st.max_turn_rate[b, i] = MAX_TURN_RATE_RADIANS
        st.adjust_gun_for_body[b, i] = False
        st.adjust_radar_for_gun[b, i] = False
        st.adjust_radar_for_body[b, i] = False
        st.in_collision[b, i] = False
        st.alive[b, i] = present
        st.robot_state[b, i] = STATE_ACTIVE if present else STATE_DEAD
    for k in range(st.bullet_active.shape[1]):
        st.bullet_active[b, k] = False
    st.time[b] = 0
    st.inactive_turn_count[b] = 0
    st.round_over[b] = False
    st.decided_turn[b] = -1


@jit_nogil
def _start_range(st, mask, positions, use_positions: bool, lo: int, hi: int) -> None:
    """``start_round`` of the battles ``b`` in ``lo .. hi - 1`` with ``mask [b]``."""
    for b in range(lo, hi):
        if mask[b]:
            start_round(b, st, positions, use_positions)


def start_rounds(st, mask, positions, use_positions: bool) -> None:
    """``start_round`` of every battle ``b`` with ``mask [B]``, in parallel over battles."""
    over_battles(_start_range, st.x.shape[0], st, mask, positions, use_positions)


def start_round_state(state: ArenaState, mask: Tensor | None = None, positions: Tensor | None = None) -> ArenaState:
    """``paltorch.arena.spawn.start_round`` run by the compiled kernel (for tests and conformance).

    Args:
        state: the arena (copied; any float dtype, computed in float64).
        mask: ``[B]`` battles to restart (all if None).
        positions: ``[B, N, 3]`` start x, y, heading or NaN for random.

    Returns:
        The new state, float64, as torch views of the kernel's numpy arrays.
    """
    st = layout.arena_arrays(state)
    b, n = st.x.shape
    m = np.ones(b, dtype=np.bool_) if mask is None else layout.numpy_of(mask).astype(np.bool_)
    use = positions is not None
    pos = layout.numpy_of(positions) if use else np.full((b, n, 3), np.nan)
    start_rounds(st, m, pos, use)
    return layout.tensors_of(st, ArenaState)
