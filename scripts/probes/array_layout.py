"""Probe (timing only, not engine code): does a turn that reaches its state through ~80 separate
arrays (namedtuples of ``[B, N]`` / ``[B, K]`` / ``[B, N, N]`` arrays, as ``paltorch.compiled`` does)
pay more per access than one packed array per shape (``[F, B, N]`` with constant field indices)?

Both variants run the same turn-shaped kernel: the event reset of every robot and robot pair, bullets
moved and tested against every robot box, robots turned, moved, clamped to the walls, tested against
every other box and "scanning" every other robot, with simplified arithmetic (no trigonometry, no
exact geometry). They are generated from one template, so they do the same arithmetic in the same
order: the probe checks that their states agree bit for bit before it times them, alternating.

    NUMBA_NUM_THREADS=1 python scripts/probes/array_layout.py [B]
"""

from __future__ import annotations

import re
import sys
import time
from collections import namedtuple

import numba
import numpy as np

B = int(sys.argv[1]) if len(sys.argv) > 1 else 600  # battles
N, K = 10, 80  # robots, bullet slots
ROBOT = ["x", "y", "heading", "gun_heading", "radar_heading", "velocity", "distance_remaining",
         "body_turn_remaining", "gun_turn_remaining", "radar_turn_remaining", "energy", "gun_heat",
         "max_velocity", "max_turn_rate", "box_x", "box_y", "over_driving", "in_collision", "alive",
         "robot_state"] + [f"extra{i}" for i in range(10)]  # [B, N] state fields  # fmt: skip
EVENT = ["fired_power", "wall_bearing", "wall_damage", "ram_bearing", "ram_victim_bearing"] + [
    f"e{i}" for i in range(1, 10)
]  # [B, N] event fields
BULLET = [
    "bx",
    "by",
    "blx",
    "bly",
    "bh",
    "bp",
    "bactive",
    "bowner",
    "ev_bx",
    "ev_by",
    "ev_hx",
    "ev_hy",
    "ev_dmg",
    "ev_en",
]  # [B, K]
PAIR = ["scanned", "scan_bearing", "scan_distance"]  # [B, N, N]

BODY = """
def turn(b, {args}):
    for i in range(N):
        for j in range(N):
            @scanned[b, i, j] = 0.0
            @scan_bearing[b, i, j] = 0.0
            @scan_distance[b, i, j] = 0.0
        @fired_power[b, i] = 0.0
        @wall_bearing[b, i] = 0.0
        @wall_damage[b, i] = 0.0
        @ram_bearing[b, i] = 0.0
        @ram_victim_bearing[b, i] = 0.0
        @e1[b, i] = 0.0
        @e2[b, i] = 0.0
        @e3[b, i] = 0.0
        @e4[b, i] = 0.0
        @e5[b, i] = 0.0
        @e6[b, i] = 0.0
        @e7[b, i] = 0.0
        @e8[b, i] = 0.0
        @e9[b, i] = 0.0
    for k in range(K):
        if @bactive[b, k] == 0.0:
            @blx[b, k] = @bx[b, k]
            @bly[b, k] = @by[b, k]
            continue
        x0 = @bx[b, k]
        y0 = @by[b, k]
        sp = 20.0 - 3.0 * @bp[b, k]
        x1 = x0 + sp * @bh[b, k]
        y1 = y0 + sp * (1.0 - @bh[b, k])
        @blx[b, k] = x0
        @bly[b, k] = y0
        @bx[b, k] = x1
        @by[b, k] = y1
        @ev_bx[b, k] = x1
        @ev_by[b, k] = y1
        @ev_hx[b, k] = x1
        @ev_hy[b, k] = y1
        if x1 < 3.0 or y1 < 3.0 or x1 > 797.0 or y1 > 597.0:
            @bactive[b, k] = 0.0
            continue
        owner = int(@bowner[b, k])
        for j in range(N):
            if j == owner or @alive[b, j] == 0.0:
                continue
            if x1 >= @box_x[b, j] and x1 <= @box_x[b, j] + 36.0 and y1 >= @box_y[b, j] and y1 <= @box_y[b, j] + 36.0:
                @energy[b, j] = @energy[b, j] - 4.0 * @bp[b, k]
                @energy[b, owner] = @energy[b, owner] + 3.0 * @bp[b, k]
                @ev_dmg[b, k] = 4.0 * @bp[b, k]
                @ev_en[b, k] = @energy[b, j]
                @bactive[b, k] = 0.0
                break
    for i in range(N):
        if @alive[b, i] == 0.0:
            @in_collision[b, i] = 0.0
            continue
        gh = @gun_heat[b, i] - 0.1
        @gun_heat[b, i] = gh if gh > 0.0 else 0.0
        h = @heading[b, i]
        t = @body_turn_remaining[b, i]
        mt = @max_turn_rate[b, i]
        dt = t if abs(t) < mt else (mt if t > 0 else -mt)
        h = h + dt
        @heading[b, i] = h
        @body_turn_remaining[b, i] = t - dt
        g = @gun_turn_remaining[b, i]
        @gun_heading[b, i] = @gun_heading[b, i] + 0.5 * g
        @gun_turn_remaining[b, i] = 0.5 * g
        r = @radar_turn_remaining[b, i]
        @radar_heading[b, i] = @radar_heading[b, i] + 0.5 * r
        @radar_turn_remaining[b, i] = 0.5 * r
        v = @velocity[b, i]
        d = @distance_remaining[b, i]
        mv = @max_velocity[b, i]
        v = v + 1.0 if d > 0 else v - 1.0
        v = mv if v > mv else (-mv if v < -mv else v)
        x = @x[b, i] + v * (h * 0.1)
        y = @y[b, i] + v * (1.0 - h * 0.1)
        wall = 0.0
        if x < 18.0:
            x = 18.0
            wall = 1.0
        if x > 782.0:
            x = 782.0
            wall = 1.0
        if y < 18.0:
            y = 18.0
            wall = 1.0
        if y > 582.0:
            y = 582.0
            wall = 1.0
        if wall > 0.0:
            @wall_damage[b, i] = abs(v) * 0.5
            @energy[b, i] = @energy[b, i] - abs(v) * 0.5
            v = 0.0
        @x[b, i] = x
        @y[b, i] = y
        @velocity[b, i] = v
        @distance_remaining[b, i] = d - v
        @box_x[b, i] = x - 18.0
        @box_y[b, i] = y - 18.0
        victim = -1
        for j in range(N):
            if j == i or @alive[b, j] == 0.0:
                continue
            if abs(@box_x[b, j] - @box_x[b, i]) < 36.0 and abs(@box_y[b, j] - @box_y[b, i]) < 36.0:
                victim = j
                break
        @in_collision[b, i] = 1.0 if victim >= 0 else 0.0
        if victim >= 0:
            @x[b, i] = x - v
            @velocity[b, i] = 0.0
            @energy[b, i] = @energy[b, i] - 0.6
            @energy[b, victim] = @energy[b, victim] - 0.6
            @ram_bearing[b, i] = 0.25 * victim
        for j in range(N):
            if j == i or @alive[b, j] == 0.0:
                continue
            dx = @x[b, j] - x
            dy = @y[b, j] - y
            if dx * @radar_heading[b, i] + dy > 0.0:
                @scanned[b, i, j] = 1.0
                @scan_bearing[b, i, j] = dx - dy
                @scan_distance[b, i, j] = dx * dx + dy * dy
    for i in range(N):
        if @energy[b, i] <= 0.0:
            @alive[b, i] = 0.0
        @robot_state[b, i] = @in_collision[b, i]
"""

ALL = ROBOT + EVENT + BULLET + PAIR
PACKED = {name: ("R", f) for f, name in enumerate(ROBOT + EVENT)}  # R [F, B, N]
PACKED |= {name: ("P", f) for f, name in enumerate(BULLET)}  # P [F, B, K]
PACKED |= {name: ("S", f) for f, name in enumerate(PAIR)}  # S [F, B, N, N]


def source(variant: str) -> str:
    """The turn's source: ``@name[...]`` becomes ``st.name[...]`` (many) or ``R[f, ...]`` (packed)."""
    if variant == "many":
        return re.sub(r"@(\w+)\[", lambda m: f"st.{m.group(1)}[", BODY).replace("{args}", "st")
    return re.sub(r"@(\w+)\[", lambda m: "{}[{}, ".format(*PACKED[m.group(1)]), BODY).replace("{args}", "R, P, S")


_opts = dict(cache=False, fastmath=False, error_model="numpy", _nrt=False)  # as paltorch.compiled.arena.jit
_ns = {"N": N, "K": K}
exec(source("many").replace("def turn", "def turn_many"), _ns)
exec(source("packed").replace("def turn", "def turn_packed"), _ns)
turn_many = numba.njit(inline="always", **_opts)(_ns["turn_many"])
turn_packed = numba.njit(inline="always", **_opts)(_ns["turn_packed"])


@numba.njit(nogil=True, **_opts)
def run_many(st, turns):
    for _ in range(turns):
        for b in range(st.x.shape[0]):
            turn_many(b, st)


@numba.njit(nogil=True, **_opts)
def run_packed(R, P, S, turns):
    for _ in range(turns):
        for b in range(R.shape[1]):
            turn_packed(b, R, P, S)


def initial_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The packed arrays of a random scene: robots anywhere, 15% of the bullet slots in flight."""
    R = np.zeros((len(ROBOT) + len(EVENT), B, N))  # [F, B, N]
    r = {name: R[f] for f, name in enumerate(ROBOT)}
    r["x"][:] = rng.uniform(18, 782, (B, N))
    r["y"][:] = rng.uniform(18, 582, (B, N))
    r["energy"][:], r["alive"][:], r["max_velocity"][:], r["max_turn_rate"][:] = 100.0, 1.0, 8.0, 0.17
    r["distance_remaining"][:] = rng.uniform(-300, 300, (B, N))
    r["body_turn_remaining"][:] = rng.uniform(-3, 3, (B, N))
    r["radar_heading"][:] = rng.uniform(-1, 1, (B, N))
    r["box_x"][:], r["box_y"][:] = r["x"] - 18, r["y"] - 18
    P = np.zeros((len(BULLET), B, K))  # [F, B, K]
    p = {name: P[f] for f, name in enumerate(BULLET)}
    p["bx"][:], p["by"][:] = rng.uniform(3, 797, (B, K)), rng.uniform(3, 597, (B, K))
    p["bactive"][:] = rng.uniform(size=(B, K)) < 0.15
    p["bp"][:], p["bh"][:] = rng.uniform(0.1, 3, (B, K)), rng.uniform(-0.5, 0.5, (B, K))
    p["bowner"][:] = rng.integers(0, N, (B, K))
    return R, P, np.zeros((len(PAIR), B, N, N))  # S [F, B, N, N]


def many_of(R: np.ndarray, P: np.ndarray, S: np.ndarray):
    """The same state as one namedtuple of separate C-contiguous arrays."""
    arrays = {name: np.ascontiguousarray(R[f]) for f, name in enumerate(ROBOT + EVENT)}
    arrays |= {name: np.ascontiguousarray(P[f]) for f, name in enumerate(BULLET)}
    arrays |= {name: np.ascontiguousarray(S[f]) for f, name in enumerate(PAIR)}
    return namedtuple("Many", ALL)(**arrays)


def main() -> None:
    R, P, S = initial_state(np.random.default_rng(0))
    st = many_of(R, P, S)
    t0 = time.perf_counter()
    run_packed(R, P, S, 50)
    run_many(st, 50)
    print(f"compile and 50 turns: {time.perf_counter() - t0:.1f} s")
    same = np.array_equal(np.stack([getattr(st, n) for n in ROBOT + EVENT]), R)
    same &= np.array_equal(np.stack([getattr(st, n) for n in BULLET]), P)
    same &= np.array_equal(np.stack([getattr(st, n) for n in PAIR]), S)
    print(f"same numbers after 50 turns: {same}")
    turns, rates = 200, {"many": [], "packed": []}
    for rep in range(7):
        for name in ("many", "packed") if rep % 2 == 0 else ("packed", "many"):
            t0 = time.perf_counter()
            run_many(st, turns) if name == "many" else run_packed(R, P, S, turns)
            rates[name].append(B * turns / (time.perf_counter() - t0))
    med = {k: sorted(v)[len(v) // 2] for k, v in rates.items()}
    print(
        f"B = {B}, battle-turns/s, median of 7 alternating runs of {turns} turns: many arrays {med['many']:,.0f}, "
        f"packed {med['packed']:,.0f}, packed / many {med['packed'] / med['many']:.2f}"
    )


if __name__ == "__main__":
    main()
