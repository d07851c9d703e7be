"""The torch geometry against the pymunk reference (``paltorch/arena/pymunk_backend.py``).

Random scenes, seeded: robots in contact (touching at 0 px, overlapping by 1e-5 px or more, stale
boxes), bullets grazing box corners (1e-7 .. 1e-1 px either side) or flying along box edges,
robots at and against walls, crowded fields, bullets crossing each other (end points exactly on
the other segment included). Both backends step each scene for many turns with the same random
commands and must agree on every state and event field to 1e-9 (float64). A disagreement prints
the smallest scene that still shows it (greedy minimisation; the hypothesis test shrinks its own).
The radar is torch in both backends (see the pymunk module), so it is not under test here.
"""

from __future__ import annotations

import math
import random
from dataclasses import fields

import pytest
import torch

from paltorch.arena import ArenaState, Commands, new_state
from paltorch.arena.geometry import box_corner
from paltorch.arena.pymunk_backend import PymunkGeometry
from paltorch.arena.step import step

TOLERANCE = 1e-9
SLOTS = 4  # bullet slots per robot in the scenes
EXACT_POWERS = (1.0, 2.0, 2.5, 3.0)  # bullet speeds 17, 14, 12.5, 11: exact in float64


# --- scenes ----------------------------------------------------------------------------------
# A scene is plain data, printable as a reproducer:
#   {"field": (w, h), "robots": [(x, y, heading_deg, velocity)], "bullets": [(owner, x, y, heading_rad, power)],
#    "seed": commands seed, "turns": turns}


def _contact(r: random.Random) -> dict:
    """Robots touching, barely overlapping or barely apart, driving into each other; stale boxes follow."""
    x0, y0 = r.randint(100, 500), r.randint(100, 400)
    gap = r.choice([0.0, 0.0, -1e-5, 1e-5, -0.5, 0.5, -2.0, 3.0])
    side = r.choice(["x", "y"])
    b = (
        (x0 + 36 + gap, y0 + r.choice([0, 0, 35, -35.5, 36]))
        if side == "x"
        else (x0 + r.choice([0, 20, 36]), y0 + 36 + gap)
    )
    h = (90, 270) if side == "x" else (0, 180)
    robots = [
        (x0, y0, h[0], r.choice([0.0, 2.0, 8.0])),
        (*b, r.choice([h[1], r.uniform(0, 360)]), r.choice([0.0, 1.0])),
    ]
    robots.append((x0 + r.choice([-36, 72, 100]), y0 + r.choice([-36, -72, 100]), r.uniform(0, 360), 0.0))
    return {"field": (800, 600), "robots": robots, "bullets": []}


def _graze(r: random.Random) -> dict:
    """Bullets that pass a box corner at a small offset, or fly along a box edge."""
    tx, ty = r.randint(150, 600) + r.choice([0.0, 0.25, 0.000005]), r.randint(150, 400) + r.choice([0.0, 0.5])
    robots = [(tx, ty, 0.0, 0.0), (60.0, 60.0, 45.0, 0.0), (740.0, 540.0, 200.0, 0.0)]
    bx, by = float(box_corner(torch.tensor(tx - 0.0, dtype=torch.float64))), float(box_corner(torch.tensor(ty)))
    bullets = []
    for k in range(r.randint(1, 4)):
        power = r.choice(EXACT_POWERS)
        speed = 20 - 3 * power
        if r.random() < 0.3:  # along an edge line, axis-aligned: exact in both algorithms
            edge_x = bx + r.choice([0.0, 36.0]) + r.choice([0.0, 0.0, 1e-6, -1e-6])
            heading = r.choice([0.0, math.pi])
            y = by - 5 - speed * r.randint(0, 2) if heading == 0.0 else by + 41 + speed * r.randint(0, 2)
            bullets.append((1 + k % 2, edge_x, y, heading, power))
            continue
        cx, cy = bx + r.choice([0.0, 36.0]), by + r.choice([0.0, 36.0])
        heading = r.uniform(0, 2 * math.pi)
        d = r.choice([1e-7, 1e-5, 1e-3, 0.1]) * r.choice([-1, 1])
        dx, dy = math.sin(heading), math.cos(heading)
        px, py = cx + d * dy, cy - d * dx  # offset along the normal of the flight line
        back = speed * (r.randint(0, 2) + r.uniform(0.1, 0.9))
        bullets.append((1 + k % 2, px - back * dx, py - back * dy, heading, power))
    return {"field": (800, 600), "robots": robots, "bullets": bullets}


def _walls(r: random.Random) -> dict:
    """Robots on, at and driving into walls (corners too); bullets about to leave the field."""
    w, h = r.choice([(800, 600), (400, 400), (1000, 500)])
    robots = []
    for _ in range(3):
        wall = r.choice(["left", "right", "bottom", "top"])
        e = r.choice([0.0, 0.0, 1e-9, 0.5, 3.0, 7.5])
        along = r.uniform(18, (h if wall in ("left", "right") else w) - 18)
        if r.random() < 0.3:
            along = 18.0 + r.choice([0.0, 2.0])  # a corner
        x, y = {
            "left": (18 + e, along),
            "right": (w - 18 - e, along),
            "bottom": (along, 18 + e),
            "top": (along, h - 18 - e),
        }[wall]
        heading = {"left": 270, "right": 90, "bottom": 180, "top": 0}[wall] + r.choice([0, 0, 30, -45, 89])
        robots.append((x, y, heading % 360, r.choice([0.0, 4.0, 8.0, -8.0])))
    bullets = [
        (
            0,
            r.choice([3.0 + 11 * k for k in range(1, 3)] + [r.uniform(4, 30)]),
            r.uniform(20, h - 20),
            1.5 * math.pi,
            3.0,
        )
    ]
    return {"field": (w, h), "robots": robots, "bullets": bullets}


def _crowded(r: random.Random) -> dict:
    """Eight robots in a small field: rams, hits and shots everywhere."""
    w, h = 400, 400
    robots = [(r.uniform(18, w - 18), r.uniform(18, h - 18), r.uniform(0, 360), r.uniform(-8, 8)) for _ in range(8)]
    bullets = []
    for _ in range(r.randint(0, 6)):
        bullets.append(
            (r.randrange(8), r.uniform(10, w - 10), r.uniform(10, h - 10), r.uniform(0, 2 * math.pi), r.uniform(0.1, 3))
        )
    return {"field": (w, h), "robots": robots, "bullets": bullets}


def _crossing(r: random.Random) -> dict:
    """Pairs of bullets of different owners crossing in the same turn, exact end-point cases included."""
    robots = [(60.0, 60.0, 0.0, 0.0), (740.0, 60.0, 0.0, 0.0), (60.0, 540.0, 0.0, 0.0), (740.0, 540.0, 0.0, 0.0)]
    bullets = []
    for pair in range(2):
        cx, cy = float(r.randint(200, 600)), float(r.randint(150, 450))
        exact = r.random() < 0.4
        h1 = r.choice([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi]) if exact else r.uniform(0, 2 * math.pi)
        h2 = h1 + (0.5 * math.pi if exact else r.uniform(0.2, 2.9)) * r.choice([-1, 1])
        for owner, hd in ((2 * pair, h1), (2 * pair + 1, h2)):
            power = r.choice(EXACT_POWERS)
            speed = 20 - 3 * power
            frac = r.choice([0.0, 1.0]) if exact else r.uniform(0, 1)  # 0 / 1: an end point on the crossing
            back = speed * (r.randint(1, 3) - frac)
            bullets.append((owner, cx - back * math.sin(hd), cy - back * math.cos(hd), hd % (2 * math.pi), power))
    return {"field": (800, 600), "robots": robots, "bullets": bullets}


KINDS = {"contact": _contact, "graze": _graze, "walls": _walls, "crowded": _crowded, "crossing": _crossing}


def make_scenes(count: int, seed: int, turns: int) -> list[dict]:
    """``count`` scenes of each kind, seeded."""
    r = random.Random(seed)
    out = []
    for kind, make in KINDS.items():
        for _ in range(count):
            s = make(r)
            s.update(kind=kind, seed=r.randrange(2**31), turns=turns)
            out.append(s)
    return out


def build(scenes: list[dict]) -> ArenaState:
    """One battle per scene (all with the same number of robots)."""
    b, n = len(scenes), len(scenes[0]["robots"])
    f64 = torch.float64
    state = new_state(
        width=torch.tensor([float(s["field"][0]) for s in scenes], dtype=f64),
        height=torch.tensor([float(s["field"][1]) for s in scenes], dtype=f64),
        team=torch.arange(n).expand(b, n).contiguous(),
        is_leader=torch.zeros(b, n, dtype=torch.bool),
        is_droid=torch.zeros(b, n, dtype=torch.bool),
        present=torch.ones(b, n, dtype=torch.bool),
        gun_cooling_rate=torch.full((b,), 0.1, dtype=f64),
        inactivity_time=torch.full((b,), 450),
        round_tail_turns=torch.zeros(b, dtype=torch.int64),
        seed=torch.zeros(b, dtype=torch.int64),
        battle_id=torch.arange(b),
        bullets_per_robot=SLOTS,
    )
    robots = torch.tensor([[list(rb) for rb in s["robots"]] for s in scenes], dtype=f64)  # [B, N, 4]
    x, y, v = robots[..., 0], robots[..., 1], robots[..., 3]
    heading = torch.deg2rad(robots[..., 2])
    active = state.bullet_active.clone()
    bx, by, bh, bp = (state.bullet_x.clone() for _ in range(4))
    for i, s in enumerate(scenes):
        used = [0] * n
        for owner, px, py, hd, power in s["bullets"]:
            if used[owner] < SLOTS:
                k = owner * SLOTS + used[owner]
                used[owner] += 1
                active[i, k], bx[i, k], by[i, k], bh[i, k], bp[i, k] = True, px, py, hd, power
    return state.replace(
        x=x, y=y, heading=heading, gun_heading=heading, radar_heading=heading, velocity=v,
        box_x=box_corner(x), box_y=box_corner(y), gun_heat=torch.zeros_like(x),
        bullet_active=active, bullet_x=bx, bullet_y=by, bullet_last_x=bx.clone(), bullet_last_y=by.clone(),
        bullet_heading=bh, bullet_power=bp,
    )  # fmt: skip


def scene_commands(scene: dict) -> list[Commands]:
    """The scene's random commands, one ``[1, N]`` set per turn (moves, turns, shots)."""
    r = random.Random(scene["seed"])
    n = len(scene["robots"])
    out = []
    for _ in range(scene["turns"]):
        c = Commands.idle(1, n)
        for i in range(n):
            if r.random() < 0.25:
                c.distance[0, i], c.set_distance[0, i] = r.choice([math.inf, -math.inf, r.uniform(-200, 200)]), True
            if r.random() < 0.15:
                c.body_turn[0, i], c.set_body_turn[0, i] = r.choice([r.uniform(-3, 3), math.pi / 2, 0.0]), True
            if r.random() < 0.25:
                c.gun_turn[0, i], c.set_gun_turn[0, i] = r.uniform(-3.2, 3.2), True
            if r.random() < 0.2:
                c.radar_turn[0, i], c.set_radar_turn[0, i] = r.uniform(-6.3, 6.3), True
            if r.random() < 0.4:
                c.fire_power[0, i], c.fire[0, i] = r.choice([*EXACT_POWERS, r.uniform(0.1, 3)]), True
        out.append(c)
    return out


def _cat_commands(cs: list[Commands]) -> Commands:
    return Commands(**{f.name: torch.cat([getattr(c, f.name) for c in cs]) for f in fields(Commands)})


def _differences(a, b) -> dict[str, float]:
    """Fields of two states / event sets that differ (float: max abs difference above TOLERANCE)."""
    out = {}
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x.is_floating_point():
            both_nan = torch.isnan(x) & torch.isnan(y)
            same_inf = torch.isinf(x) & (x == y)
            diff = torch.where(both_nan | same_inf, 0.0, (x - y).abs())
            diff = torch.nan_to_num(diff, nan=math.inf)
            worst = float(diff.max()) if diff.numel() else 0.0
            if worst > TOLERANCE:
                out[f.name] = worst
        elif not torch.equal(x, y):
            out[f.name] = math.inf
    return out


def _compare(a, b) -> tuple[torch.Tensor, float]:
    """``[B]`` bool (the battle differs in some field beyond TOLERANCE) and the largest float difference."""
    bad = torch.zeros(a.time.shape[0] if isinstance(a, ArenaState) else a.fired.shape[0], dtype=torch.bool)
    worst = 0.0
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x.is_floating_point():
            d = (x - y).abs()
            d = torch.where((x == y) | (torch.isnan(x) & torch.isnan(y)), 0.0, torch.nan_to_num(d, nan=math.inf))
            ok = d <= TOLERANCE
            finite = d[torch.isfinite(d)]
            worst = max(worst, float(finite.max()) if finite.numel() else 0.0)
        else:
            ok = x == y
        bad |= ~ok.reshape(ok.shape[0], -1).all(-1)
    return bad, worst


def run_both(scenes: list[dict], geometry: PymunkGeometry | None = None) -> tuple[torch.Tensor, float, int]:
    """Steps the scenes with both backends.

    Returns:
        the first differing turn of each scene (-1: none), the largest float difference seen in
        agreeing fields, and the number of turns.
    """
    geo = (geometry or PymunkGeometry()).as_geometry()
    s_t = s_p = build(scenes)
    per_scene = [scene_commands(s) for s in scenes]
    first_bad = torch.full((len(scenes),), -1)
    worst = 0.0
    turns = scenes[0]["turns"]
    for t in range(turns):
        c = _cat_commands([p[t] for p in per_scene])
        s_t, e_t = step(s_t, c, validate=False)
        s_p, e_p = step(s_p, c, validate=False, geometry=geo)
        bad_s, worst_s = _compare(s_t, s_p)
        bad_e, worst_e = _compare(e_t, e_p)
        bad = bad_s | bad_e
        first_bad = torch.where(bad & (first_bad < 0), t, first_bad)
        if bool(bad.any()):  # one differing turn is enough: go on from the torch state there
            s_p = ArenaState(**{f.name: torch.where(_expand(~bad, getattr(s_p, f.name)), getattr(s_p, f.name), getattr(s_t, f.name)) for f in fields(ArenaState)})  # fmt: skip
        else:
            worst = max(worst, worst_s, worst_e)
    return first_bad, worst, turns


def _expand(mask: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
    return mask.reshape(-1, *([1] * (t.dim() - 1)))


def disagrees(scene: dict, geometry: PymunkGeometry | None = None) -> bool:
    first_bad, _, _ = run_both([scene], geometry)
    return bool(first_bad[0] >= 0)


def minimise(scene: dict, geometry: PymunkGeometry | None = None) -> dict:
    """Greedily drops turns, bullets and robots while the scene still shows a difference."""
    scene = dict(scene)
    first_bad, _, _ = run_both([scene], geometry)
    scene["turns"] = int(first_bad[0]) + 1
    changed = True
    while changed:
        changed = False
        for i in range(len(scene["bullets"])):
            trial = dict(scene, bullets=scene["bullets"][:i] + scene["bullets"][i + 1 :])
            if disagrees(trial, geometry):
                scene, changed = trial, True
                break
        if changed:
            continue
        n = len(scene["robots"])
        for i in range(n):
            if n <= 1:
                break
            bullets = [(o - (o > i), *rest) for o, *rest in scene["bullets"] if o != i]
            trial = dict(scene, robots=scene["robots"][:i] + scene["robots"][i + 1 :], bullets=bullets)
            if disagrees(trial, geometry):
                scene, changed = trial, True
                break
    return scene


def describe(scene: dict, geometry: PymunkGeometry | None = None) -> str:
    """The differing fields of a scene at its first differing turn, for the failure message."""
    geo = (geometry or PymunkGeometry()).as_geometry()
    s_t = s_p = build([scene])
    for t, c in enumerate(scene_commands(scene)):
        s_t, e_t = step(s_t, c, validate=False)
        s_p, e_p = step(s_p, c, validate=False, geometry=geo)
        d = {**_differences(s_t, s_p), **{"events." + k: v for k, v in _differences(e_t, e_p).items()}}
        if d:
            return f"turn {t + 1}: {d}"
    return "no difference"


def check_scenes(scenes: list[dict], geometry: PymunkGeometry | None = None) -> tuple[int, float]:
    """Runs the scenes grouped by robot count; fails with a minimal reproducer on any difference."""
    by_n: dict[int, list[dict]] = {}
    for s in scenes:
        by_n.setdefault(len(s["robots"]), []).append(s)
    turns, worst = 0, 0.0
    for group in by_n.values():
        first_bad, float_max, t = run_both(group, geometry)
        turns += t * len(group)
        worst = max(worst, float_max)
        bad = (first_bad >= 0).nonzero().flatten().tolist()
        if bad:
            small = minimise(group[bad[0]], geometry)
            pytest.fail(
                f"{len(bad)} of {len(group)} scenes differ between the torch and pymunk geometry; smallest "
                f"reproducer:\n{small!r}\n{describe(small, geometry)}"
            )
    return turns, worst


# --- tests -------------------------------------------------------------------------------------


@pytest.mark.slow
def test_backends_agree_on_random_scenes():
    """300 seeded scenes (60 of each kind) x 50 turns: identical events and states to 1e-9."""
    scenes = make_scenes(60, seed=20261212, turns=50)
    turns, worst = check_scenes(scenes)
    assert turns == 300 * 50
    assert worst <= TOLERANCE


@pytest.mark.slow
def test_backends_agree_on_a_long_crowded_battle():
    """Eight robots, 300 turns: rams, wall hits and deaths accumulate."""
    r = random.Random(7)
    scenes = [dict(_crowded(r), kind="crowded", seed=s, turns=300) for s in range(2)]
    check_scenes(scenes)


def test_pymunk_geometry_predicates_on_drawn_cases():
    """The pymunk answers on hand-drawn edge cases (spec §1.3, §6.4, §7, §8)."""
    g = PymunkGeometry()
    f = torch.tensor
    box_x, box_y = f([[100.0, 136.0, 300.0]]), f([[100.0, 100.0, 300.0]])  # robot 1 touches robot 0
    overlap = g.boxes_overlap(box_x, box_y, box_x, box_y)
    assert overlap[0].tolist() == [[True, False, False], [False, True, False], [False, False, True]]
    overlap = g.boxes_overlap(box_x - f([[0.0, 1e-5, 0.0]]), box_y, box_x, box_y)
    assert bool(overlap[0, 1, 0])  # 1e-5 px of overlap is a collision
    # a segment along the left edge, one ending on the bottom edge, one passing the corner by 1e-7
    seg = f([[100.0, 50.0, 89.0], [50.0, 90.0, 50.0], [100.0, 118.0, 89.9999999], [150.0, 100.0, 120.0]])
    owner = f([[2, 2, 2]])
    victim = g.bullets_hit_robots(
        seg[0:1], seg[1:2], seg[2:3], seg[3:4], owner, f([[True] * 3]), box_x, box_y, f([[True] * 3])
    )
    assert victim[0].tolist() == [0, 0, -1]
    # found by this suite: along the left edge x = 490 into a box at y 367..403 (Chipmunk's own
    # segment query misses it by 1 ulp; the end point (490, 388) lies on the edge)
    one = f([[True]])
    hit = g.bullets_hit_robots(
        f([[490.0]]), f([[405.0]]), f([[490.0]]), f([[388.0]]), f([[1]]), one, f([[490.0]]), f([[367.0]]), one
    )
    assert hit.tolist() == [[0]]
    # walls: x = 18 touches (no hit), 17.999 hits; bullets at x = 3 hit, 3.0001 do not
    w, h = f([[800.0]]), f([[600.0]])
    left, right, bottom, top = g.wall_contacts(f([[18.0, 17.999, 782.0, 782.5]]), f([[300.0] * 4]), w, h)
    assert left[0].tolist() == [False, True, False, False] and right[0].tolist() == [False, False, False, True]
    missed = g.bullets_hit_walls(f([[3.0, 3.0001, 797.0, -5.0]]), f([[300.0] * 4]), w, h, f([[True] * 4]))
    assert missed[0].tolist() == [True, False, True, True]
    # bullets: crossing, end point on the other, collinear (never), same owner (never)
    lx, ly = f([[0.0, 5.0, 20.0, 30.0, 0.0, 5.0]]), f([[0.0, -5.0, 0.0, 0.0, 50.0, 45.0]])
    x, y = f([[10.0, 5.0, 40.0, 50.0, 10.0, 5.0]]), f([[0.0, 0.0, 0.0, 0.0, 50.0, 55.0]])
    partner = g.bullets_hit_bullets(lx, ly, x, y, f([[0, 1, 2, 3, 4, 4]]), f([[True] * 6]))
    assert partner[0].tolist() == [1, 0, -1, -1, -1, -1]


@pytest.mark.parametrize("kind", ["contact", "walls", "crossing"])
def test_the_comparison_has_teeth(kind, monkeypatch):
    """A deliberately wrong rule in the pymunk provider is caught (and the suite reports a scene)."""
    from paltorch.arena import pymunk_backend

    if kind == "contact":  # touching boxes count as overlapping (Rectangle2D.intersects is strict)
        monkeypatch.setattr(
            pymunk_backend.BattleSpace,
            "robots_overlapping",
            lambda self, bx, by: sorted(i.robot for i in self.space.bb_query(pymunk_backend.pymunk.BB(bx, by, bx + 36, by + 36), pymunk_backend._ROBOTS)),
        )  # fmt: skip
    elif kind == "walls":  # the sign of the wall test flipped: touching the wall counts
        monkeypatch.setattr(
            pymunk_backend.BattleSpace,
            "walls_within",
            lambda self, px, py, d: {i for i, dist in enumerate(self.wall_distances(px, py)) if dist <= d},
        )
    else:  # end points no longer count in the bullet-bullet test
        monkeypatch.setattr(pymunk_backend, "segments_collide", _open_segments_collide)
    scenes = make_scenes(20, seed=5, turns=30)
    scenes = [s for s in scenes if s["kind"] == kind]
    with pytest.raises(pytest.fail.Exception, match="smallest reproducer"):
        check_scenes(scenes)


def _open_segments_collide(seg_a, seg_b) -> bool:
    """``segments_collide`` without the end points (Chipmunk's open segment query alone)."""
    a0, a1, b0, b1 = seg_a.a, seg_a.b, seg_b.a, seg_b.b
    if (a1.y - a0.y) * (b1.x - b0.x) == (a1.x - a0.x) * (b1.y - b0.y):
        return False
    return seg_b.segment_query(a0, a1, 0.0) is not None or seg_a.segment_query(b0, b1, 0.0) is not None


hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies


@st.composite
def _scenes(draw) -> dict:
    n = draw(st.integers(2, 5))
    coord = st.one_of(st.integers(18, 400).map(float), st.floats(18, 400, allow_nan=False))
    robots = [
        (draw(coord), draw(coord), draw(st.sampled_from([0.0, 90.0, 180.0, 270.0, 45.0, 13.7])), draw(st.sampled_from([0.0, 8.0, -3.0])))
        for _ in range(n)
    ]  # fmt: skip
    bullets = [
        (draw(st.integers(0, n - 1)), draw(coord), draw(coord), draw(st.sampled_from([0.0, math.pi / 2, 1.0, 4.0])), draw(st.sampled_from(EXACT_POWERS)))
        for _ in range(draw(st.integers(0, 4)))
    ]  # fmt: skip
    return {"field": (418, 418), "robots": robots, "bullets": bullets, "seed": draw(st.integers(0, 1000)), "turns": 20}


@pytest.mark.slow
@hypothesis.settings(max_examples=12, deadline=None, derandomize=True, database=None)
@hypothesis.given(_scenes())
def test_backends_agree_hypothesis(scene):
    """Property: any small scene (integer-or-float positions in a 418 x 418 field) gives the same turns."""
    first_bad, _, _ = run_both([scene])
    assert int(first_bad[0]) < 0, describe(scene)
