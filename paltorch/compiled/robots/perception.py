"""What a PAL robot knows, and its Table 2 state, for one battle; twin of ``paltorch.robots.perception``.

Observer ``i`` and robot ``j`` are loop indices instead of tensor axes; the numbers are those of
the torch functions, expression by expression. What differs, and why:

- Sums over the robots (``mean_position``, the mean teammate distance and the enemy spread of
  ``table2_state``) are added in the order ATen's CPU ``sum`` adds a contiguous float64 row
  (``ordered_sums``), so that they agree with torch bit for bit, not only to rounding.
- ``sin`` / ``cos`` are the C library's (``math``), ``atan2`` / ``hypot`` Java's StrictMath
  (``compiled.arena.fdlibm``); torch's CPU kernels (SLEEF) differ from both in the last bit for
  about 0.2 % of arguments, so a scanned position or a distance can differ by 1 ulp.
- ``observe`` reads the messages of scripted robots as ``NO_MESSAGE`` from a ``scripted [B, N]``
  mask instead of a copy of the events (``Lineup.pal_view``). ``Perception.empty`` is
  ``programs.start_round``.
- Where torch evaluates a formula for every pair and masks it afterwards (``torch.where``), the
  loops evaluate it only where the mask holds; the masked-out values were never used.
- Loops call only helpers of scalars (``_member``, ``_term``): a call that numba does not inline
  and that takes arrays costs an atomic reference-count increment and decrement per array
  (measured: 0.25 us per call of an 8-array term, 30x the term itself).
- The functions take the arrays they read, not the layout's namedtuples: every numba function
  whose signature holds a namedtuple of ~50 arrays costs about 1.5 s of compile time per such
  argument (measured with numba 0.68: a trivial function of 4 of them, 6 s). Array names: ``x, y, team`` the
  arena's ``[B, N]``; ``known, px, py`` the perception's ``known, x, y [B, N, N]``.
"""

from __future__ import annotations

import math

from paltorch.arena.commands import NO_MESSAGE
from paltorch.compiled.arena import fdlibm
from paltorch.compiled.arena.jit import jit
from paltorch.compiled.robots import comms, hits
from paltorch.robots.perception import ENEMY_SPREAD, LOW_ENERGY, STATE_RADICES, TEAM_FAR, TEAM_NEAR

LOW_RADIX, BIG_RADIX, REQUESTS_RADIX, NEAR_RADIX, GROUPING_RADIX = STATE_RADICES
_SIMD_WIDTH = 4  # float64 lanes of ATen's sum kernel (Vectorized<double>, 256-bit; also on AVX-512 CPUs)
_ILP = 4  # its independent accumulators (row_sum's ilp_factor)

# terms of ordered_sums: what is added for robot j of observer i
ENEMY_X, ENEMY_Y, MATE_X, MATE_Y, MATE_DISTANCE, ENEMY_SQUARED_SPREAD = range(6)
ENEMIES, MATES = 0, 1  # the ``which`` masks of mean_position / closest


@jit
def relations(b: int, i: int, j: int, team) -> tuple[bool, bool]:
    """``relations``: (j is an enemy of i, j is a teammate of i); a robot is neither to itself."""
    same = team[b, i] == team[b, j]
    return not same, same and i != j


@jit
def _member(which: int, i: int, j: int, team_i: int, team_j: int) -> bool:
    """Robot j is in observer i's ``which`` (``ENEMIES`` / ``MATES``) of ``relations``; scalars only."""
    if which == ENEMIES:
        return team_i != team_j
    return team_i == team_j and i != j


@jit
def _term(kind: int, i: int, j: int, team_i: int, team_j: int, known: bool, xj: float, yj: float, xi: float,
          yi: float, cx: float, cy: float) -> float:  # fmt: skip
    """Robot j's term of a masked sum of observer i (the torch expression before ``.sum(-1)``).

    Scalars only (``xj, yj`` the track, ``xi, yi`` the observer's centre), so that calling it in a
    loop costs no array reference counting.
    """
    enemies = kind == ENEMY_X or kind == ENEMY_Y or kind == ENEMY_SQUARED_SPREAD
    sel = known and _member(ENEMIES if enemies else MATES, i, j, team_i, team_j)
    if kind == ENEMY_X or kind == MATE_X:
        return xj * (1.0 if sel else 0.0)  # (p.x * w)
    if kind == ENEMY_Y or kind == MATE_Y:
        return yj * (1.0 if sel else 0.0)
    if not sel:
        return 0.0  # torch.where(mask, value, 0.0)
    if kind == MATE_DISTANCE:
        return fdlibm.hypot(xj - xi, yj - yi)  # distances_to_tracks
    dx = xj - cx
    dy = yj - cy
    return dx * dx + dy * dy  # (p.x - mx) ** 2 + (p.y - my) ** 2


@jit
def _accumulate(q: int, value: float, a0: float, a1: float, a2: float, a3: float):
    """``value`` added into accumulator ``q`` of four (ATen's ``row_sum`` accumulators)."""
    if q == 0:
        a0 += value
    elif q == 1:
        a1 += value
    elif q == 2:
        a2 += value
    else:
        a3 += value
    return a0, a1, a2, a3


@jit
def _add_lane(total: float, a0: float, a1: float, a2: float, a3: float) -> float:
    """``total`` plus a complete lane: accumulators 1, 2, 3 added into 0 in turn, then 0 onto the total."""
    return total + (((a0 + a1) + a2) + a3)


@jit
def _kind_term(kind: int, i: int, j: int, team_i: int, team_j: int, known: bool, xj: float, yj: float, xi: float,
               yi: float, cx: float, cy: float) -> float:  # fmt: skip
    """``_term``, or 0.0 for ``kind`` -1 (no sum)."""
    if kind < 0:
        return 0.0
    return _term(kind, i, j, team_i, team_j, known, xj, yj, xi, yi, cx, cy)


@jit
def ordered_sums(kind0: int, kind1: int, kind2: int, b: int, i: int, x, y, team, known, px, py, cx: float,
                 cy: float) -> tuple[float, float, float, int, int]:  # fmt: skip
    """``values.sum(-1)`` of observer i's N terms of up to three kinds (``kind1`` / ``kind2`` -1: none,
    sum 0), each added in the order of ATen's CPU ``sum``, in one pass; and the counts of observer i's
    known ``ENEMIES`` and ``MATES`` (``(p.known & which).sum(-1)``).

    ATen sums a contiguous float64 row of n values (``cascade_sum`` -> ``vectorized_inner_sum``,
    SumKernel.cpp) as ``V = n // 4`` vectors of 4 lanes: vector v goes into accumulator ``v % 4``
    while whole groups of 4 vectors remain, the rest into accumulator 0, then accumulators 1-3 are
    added into 0; the scalar tail (values ``4 V .. n - 1``) is added first, then the 4 lanes in
    order, and the result onto the zeroed output. (Its multi-level cascade starts only at n >= 256,
    above the 255 robots PAL programs allow.) The loops visit the values in that order: the tail,
    then lane by lane the lane's value of every vector (value ``j = 4 v + lane``); each kind has its
    own accumulators, so each sum is the one a pass of its own gives. ``cx, cy``: the centre of
    ``ENEMY_SQUARED_SPREAD``. (One pass for several sums: ``table2_state`` made seven passes over the
    robots, one sum or count each, and perception was a quarter of the fused loop's time; lane and
    vector are counted in nested loops instead of a ``divmod`` of the step by ``V``, a 64-bit integer
    division per term.)
    """
    n = x.shape[1]
    vectors = n // _SIMD_WIDTH
    grouped = vectors // _ILP * _ILP  # vectors added round-robin into the 4 accumulators
    team_i, xi, yi = team[b, i], x[b, i], y[b, i]
    total0 = 0.0
    total1 = 0.0
    total2 = 0.0
    enemies = 0
    mates = 0
    for j in range(n):
        if known[b, i, j]:
            if _member(ENEMIES, i, j, team_i, team[b, j]):
                enemies += 1
            elif _member(MATES, i, j, team_i, team[b, j]):
                mates += 1
    for j in range(vectors * _SIMD_WIDTH, n):  # the scalar tail
        kj, xj, yj, tj = known[b, i, j], px[b, i, j], py[b, i, j], team[b, j]
        total0 += _term(kind0, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
        total1 += _kind_term(kind1, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
        total2 += _kind_term(kind2, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
    for lane in range(_SIMD_WIDTH):
        a00 = a01 = a02 = a03 = 0.0
        a10 = a11 = a12 = a13 = 0.0
        a20 = a21 = a22 = a23 = 0.0
        for v in range(vectors):
            j = v * _SIMD_WIDTH + lane
            q = v % _ILP if v < grouped else 0
            kj, xj, yj, tj = known[b, i, j], px[b, i, j], py[b, i, j], team[b, j]
            value = _term(kind0, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
            a00, a01, a02, a03 = _accumulate(q, value, a00, a01, a02, a03)
            value = _kind_term(kind1, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
            a10, a11, a12, a13 = _accumulate(q, value, a10, a11, a12, a13)
            value = _kind_term(kind2, i, j, team_i, tj, kj, xj, yj, xi, yi, cx, cy)
            a20, a21, a22, a23 = _accumulate(q, value, a20, a21, a22, a23)
        if vectors > 0:  # the lane is complete (a lane of no vector, n < 4, adds nothing)
            total0 = _add_lane(total0, a00, a01, a02, a03)
            total1 = _add_lane(total1, a10, a11, a12, a13)
            total2 = _add_lane(total2, a20, a21, a22, a23)
    return 0.0 + total0, 0.0 + total1, 0.0 + total2, enemies, mates


@jit
def torch_order_sum(kind: int, b: int, i: int, x, y, team, known, px, py, cx: float, cy: float) -> float:
    """``values.sum(-1)`` of observer i's N terms ``kind``, added in the order of ATen's CPU ``sum``
    (``ordered_sums`` of one kind). ``cx, cy``: the centre of ``ENEMY_SQUARED_SPREAD``."""
    return ordered_sums(kind, -1, -1, b, i, x, y, team, known, px, py, cx, cy)[0]


@jit
def observe(
    b: int, x, y, heading, velocity, energy, alive, team, time, scanned, scan_bearing, scan_distance, bullet_victim,
    bullet_owner, bullet_damage, message, scripted, known, px, py, track_heading, track_velocity, track_energy,
    seen_time, last_damage, last_shooter, urgent_time, urgent_attacker, normal_time, named_target, named_time,
    scripted_too: bool,
) -> None:  # fmt: skip
    """``observe``: updates battle b's knowledge with one turn's events, on the arena after that turn.

    Args: the arena's ``x .. team [B, N]`` and ``time [B]``; the events' ``scanned, scan_bearing,
    scan_distance [B, N, N]``, ``bullet_victim, bullet_owner, bullet_damage [B, K]`` and ``message
    [B, N]``; ``scripted [B, N]``, robots whose messages PAL robots ignore (``Lineup.pal_view``);
    then every perception field (``px, py, track_*`` are its ``x, y, heading, velocity, energy``),
    updated in place; the scans and messages of scripted observers only with ``scripted_too`` (as
    the torch function; nothing reads them, since the sample team commands those robots).
    """
    n = x.shape[1]
    t = time[b]
    # scans (ScannedRobotEvent); RobotDeathEvent drops the track
    for i in range(n):
        if scripted[b, i] and not scripted_too:
            continue
        for j in range(n):
            if scanned[b, i, j]:
                angle = heading[b, i] + scan_bearing[b, i, j]
                px[b, i, j] = x[b, i] + scan_distance[b, i, j] * math.sin(angle)
                py[b, i, j] = y[b, i] + scan_distance[b, i, j] * math.cos(angle)
                track_heading[b, i, j] = heading[b, j]
                track_velocity[b, i, j] = velocity[b, j]
                track_energy[b, i, j] = energy[b, j]
                seen_time[b, i, j] = t
            known[b, i, j] = (known[b, i, j] or scanned[b, i, j]) and alive[b, j]
    # bullet hits taken (HitByBulletEvent): the largest of this turn's hits counts as the latest
    hits.largest_damage(b, bullet_victim, bullet_damage, last_damage)
    hits.last_slot(b, bullet_victim, bullet_owner, bullet_damage, -math.inf, team, last_shooter)
    # messages sent at t-1, received now (MessageEvent) by living teammates; the lowest sender with a help wins
    for i in range(n):
        if not alive[b, i] or (scripted[b, i] and not scripted_too):
            continue
        got_help = False
        got_target = False
        for j in range(n):
            if j == i or team[b, j] != team[b, i]:
                continue
            target, attacker = comms.decode(NO_MESSAGE if scripted[b, j] else message[b, j], n)
            if attacker >= 0 and not got_help:
                got_help = True
                urgent_attacker[b, i] = attacker
            if target >= 0:
                got_target = True
                named_target[b, i, j] = target
                named_time[b, i, j] = t
        if got_help:
            urgent_time[b, i] = t
        if got_target:
            normal_time[b, i] = t


@jit
def distances_to_tracks(b: int, i: int, j: int, x, y, px, py) -> float:
    """``distances_to_tracks``: distance from observer i's current centre to j's last known position."""
    return fdlibm.hypot(px[b, i, j] - x[b, i], py[b, i, j] - y[b, i])


@jit
def mean_position(b: int, i: int, x, y, team, known, px, py, which: int) -> tuple[float, float, bool]:
    """``mean_position``: mean last known position of observer i's known ``ENEMIES`` / ``MATES``, and
    whether there is one."""
    kx, ky = (ENEMY_X, ENEMY_Y) if which == ENEMIES else (MATE_X, MATE_Y)
    sx, sy, _, enemies, mates = ordered_sums(kx, ky, -1, b, i, x, y, team, known, px, py, 0.0, 0.0)
    count = enemies if which == ENEMIES else mates
    denom = float(max(count, 1))
    return sx / denom, sy / denom, count > 0


@jit
def closest(b: int, i: int, x, y, team, known, px, py, which: int) -> int:
    """``closest``: the known robot of ``which`` nearest to observer i (first index on ties), -1 if none."""
    best = -1
    best_d = math.inf
    for j in range(x.shape[1]):
        if known[b, i, j] and _member(which, i, j, team[b, i], team[b, j]):
            d = fdlibm.hypot(px[b, i, j] - x[b, i], py[b, i, j] - y[b, i])  # distances_to_tracks
            if best < 0 or d < best_d:
                best = j
                best_d = d
    return best


@jit
def table2_state(
    b: int, i: int, time, energy, x, y, team, known, px, py, last_damage, urgent_time, normal_time, tac
) -> int:
    """``table2_state``: robot i's Table 2 state index in [0, 72) (mixed radix ``STATE_RADICES``).

    Args: the arena's ``time [B]``, ``energy, x, y, team [B, N]``; the perception's ``known, x, y
    [B, N, N]`` and ``last_damage, urgent_time, normal_time [B, N]``; ``TacticsValues``.
    """
    t = time[b]
    low = 1 if energy[b, i] <= LOW_ENERGY else 0
    big = 1 if last_damage[b, i] >= tac.help_damage else 0
    if t - urgent_time[b, i] < tac.recent_turns:
        requests = 2
    elif t - normal_time[b, i] < tac.recent_turns:
        requests = 1
    else:
        requests = 0
    # one pass: the enemies' mean position (mean_position) and the mates' distances, with both counts
    ex, ey, mate_sum, enemy_count, mate_count = ordered_sums(
        ENEMY_X, ENEMY_Y, MATE_DISTANCE, b, i, x, y, team, known, px, py, 0.0, 0.0
    )
    near = 2
    if mate_count > 0:
        mean_mate_distance = mate_sum / float(mate_count)
        near = 0 if mean_mate_distance < TEAM_NEAR else (1 if mean_mate_distance <= TEAM_FAR else 2)
    grouping = 0
    if enemy_count >= 2:
        mx, my = ex / float(enemy_count), ey / float(enemy_count)
        spread_sum = torch_order_sum(ENEMY_SQUARED_SPREAD, b, i, x, y, team, known, px, py, mx, my)
        grouping = 1 if math.sqrt(spread_sum / float(enemy_count)) >= ENEMY_SPREAD else 0
    index = 0
    index = index * LOW_RADIX + low
    index = index * BIG_RADIX + big
    index = index * REQUESTS_RADIX + requests
    index = index * NEAR_RADIX + near
    return index * GROUPING_RADIX + grouping
