"""The compiled turn against the torch turn, per turn from the same state (style.md 4.16), plus
hand-made scenes where Robocode's sequential order matters, batch / thread independence,
determinism and invariants.

Differential: torch states mid-battle (random battles played with ``scripts/bench.py``'s random
commands, and the seeded scenes of ``tests/arena/test_differential.py``) are converted, both engines
run ONE turn with the same commands, and every state and event field is compared by name to 1e-9.
Turns where the engines legitimately differ (the torch engine resolves robots and bullets together,
the compiled one in index order) are recognised from the torch results and left out, and counted.
"""

from __future__ import annotations

import math
import sys
from dataclasses import fields
from pathlib import Path

import numba
import numpy as np
import pytest
import torch

from paltorch.arena import Arena, ArenaConfig, ArenaState, Commands
from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.constants import RADAR_SCAN_RADIUS
from paltorch.arena.events import TurnEvents
from paltorch.arena.geometry import PieArc, box_corner, boxes_intersect, intersects_line
from paltorch.arena.rules.bullets import segments_cross
from paltorch.arena.rules.radar import scan_sweep
from paltorch.arena.step import step
from paltorch.compiled import layout
from paltorch.compiled.arena import make_scratch, start_rounds, step_battles, step_state

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "scripts"))
sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from bench import random_commands  # noqa: E402

from tests.arena.helpers import commands as named_commands  # noqa: E402
from tests.arena.helpers import scene  # noqa: E402
from tests.arena.test_differential import _cat_commands, build, make_scenes, scene_commands  # noqa: E402

TOLERANCE = 1e-9


# --- comparison -----------------------------------------------------------------------------------


def _differences(a, b) -> list[dict[str, float]]:
    """Per battle, the fields that differ between two states / event sets (floats: the largest
    difference, where beyond TOLERANCE; NaN equals NaN; other dtypes: inf). One pass over the fields
    for the whole batch."""
    worst = {}  # field -> [B] float64
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if x.is_floating_point():
            same = (x == y) | (torch.isnan(x) & torch.isnan(y))
            d = torch.where(same, 0.0, torch.nan_to_num((x - y).abs(), nan=math.inf)).to(torch.float64)
            bad = d.reshape(d.shape[0], -1).amax(1) if d[0].numel() else torch.zeros(d.shape[0], dtype=torch.float64)
            worst[f.name] = torch.where(bad > TOLERANCE, bad, 0.0)
        else:
            ne = (x != y).reshape(x.shape[0], -1).any(1) if x[0].numel() else torch.zeros(x.shape[0], dtype=torch.bool)
            worst[f.name] = torch.where(ne, math.inf, 0.0)
    names = list(worst)
    table = torch.stack([worst[k] for k in names], 1).tolist()  # [B, F]
    return [{k: v for k, v in zip(names, row, strict=True) if v > 0} for row in table]


def _order_sensitive(s: ArenaState, t: ArenaState, e: TurnEvents, i: int) -> str | None:
    """Why turn ``s -> t`` (torch) of battle ``i`` may legitimately differ in index order, or None.

    Robots: a ram whose victim moved or turned, any two robots in contact (old or new boxes) that
    both moved, a robot rammed twice, a rammed robot that rams, a ram that disables or kills, rams
    and zaps in one turn, a leader's death. Bullets: a segment touching two robots, a robot touched
    by two segments, a robot hit while its own bullet hits, a segment crossing another bullet's
    previous segment or two others, a dead shooter's hit.
    """
    n = s.num_robots
    eye = torch.eye(n, dtype=torch.bool)
    alive0 = s.alive[i]
    moved = (t.box_x[i] != s.box_x[i]) | (t.box_y[i] != s.box_y[i]) | (t.x[i] != s.x[i]) | (t.y[i] != s.y[i])
    posed = moved | (t.heading[i] != s.heading[i]) | e.ram_victim[i].ge(0) | e.wall_hit[i]
    rv = e.ram_victim[i]
    rams = rv[rv >= 0]
    if rams.numel():
        if bool(posed[rams].any()) or rams.unique().numel() < rams.numel():
            return "ram on a moving victim or on one victim twice"
        if bool((t.energy[i][rams] == 0).any()) or bool(e.zapped[i].any()):
            return "ram that disables or kills, or rams and zaps"
    both = (alive0 & moved)[:, None] & (alive0 & moved)[None, :] & ~eye
    for ax, ay in ((s.box_x[i], s.box_y[i]), (t.box_x[i], t.box_y[i])):
        for bx, by in ((s.box_x[i], s.box_y[i]), (t.box_x[i], t.box_y[i])):
            if bool((both & boxes_intersect(ax[:, None], ay[:, None], bx[None, :], by[None, :])).any()):
                return "two moving robots in contact"
    if bool((e.died[i] & s.is_leader[i]).any()):
        return "a leader died"
    per = s.bullets_per_robot
    k = s.bullet_active.shape[1]
    owner = torch.arange(k) // per
    flew = e.bullet_flew[i] & ~e.bullet_missed[i]
    seg = [t.bullet_last_x[i], t.bullet_last_y[i], t.bullet_x[i], t.bullet_y[i]]
    touch = intersects_line(s.box_x[i][None, :], s.box_y[i][None, :], *(v[:, None] for v in seg))  # [K, N]
    touch = touch & flew[:, None] & alive0[None, :] & (owner[:, None] != torch.arange(n)[None, :])
    if bool((touch.sum(1) > 1).any()):
        return "a segment touches two robots"
    if bool((touch.sum(0) > 1).any()):
        return "a robot touched by two segments"
    victims = e.bullet_victim[i]
    hit = victims >= 0
    if bool((hit & ~alive0[owner]).any()):
        return "a dead shooter's hit"
    if bool(torch.isin(victims[hit], owner[hit]).any()):
        return "a robot hit while its own bullet hits"
    a = [v[:, None] for v in seg]  # the updated bullet (rows)
    c = [v[None, :] for v in seg]  # the other bullet (columns), this turn's segment
    other = flew[:, None] & flew[None, :] & (owner[:, None] != owner[None, :])
    cross = other & (segments_cross(*c, *a) | segments_cross(*a, *c))
    if bool((cross.sum(1) > 1).any()):
        return "a segment crosses two others"
    prev = [v[None, :] for v in (s.bullet_last_x[i], s.bullet_last_y[i], s.bullet_x[i], s.bullet_y[i])]
    later = torch.arange(k)[None, :] > torch.arange(k)[:, None]  # column c is updated after row a
    older = flew[:, None] & s.bullet_active[i][None, :] & (owner[:, None] != owner[None, :])  # before its wall test
    if bool((older & later & segments_cross(*prev, *a)).any()):
        return "a segment crosses a previous segment"
    return None


def _exact_scans_for_stale_boxes(s: ArenaState, t: ArenaState, e: TurnEvents, got: TurnEvents, i: int) -> int:
    """Where the torch scan's broad phase missed a stale box, put the exact answer into ``e``.

    ``paltorch.arena.rules.radar.scan`` rejects pairs by the target's centre, but a box left stale by
    an at-fault ram (spec §1.4) is centred up to 8 px away, so it can drop a scan that the exact
    ``Arc2D`` test makes. For the pairs where the engines disagree and the target's box is stale, the
    exact test decides (run here with the torch ``PieArc``). Returns the number of pairs fixed.
    """
    fixed = 0
    for a, b in (e.scanned[i] != got.scanned[i]).nonzero().tolist():
        if float(t.box_x[i, b]) == float(box_corner(t.x[i, b : b + 1])[0]) and float(t.box_y[i, b]) == float(
            box_corner(t.y[i, b : b + 1])[0]
        ):
            continue  # not stale: a real difference
        start, extent = scan_sweep(s.radar_heading[i, a : a + 1], t.radar_heading[i, a : a + 1])
        arc = PieArc(t.x[i, a : a + 1], t.y[i, a : a + 1], RADAR_SCAN_RADIUS, start, extent)
        bx, by = t.box_x[i, b : b + 1], t.box_y[i, b : b + 1]
        if not bool((arc.start_line_touches(bx, by) | arc.intersects_box(bx, by))[0]):
            continue
        dx, dy = t.x[i, b] - t.x[i, a], t.y[i, b] - t.y[i, a]
        e.scanned[i, a, b] = True
        e.scan_bearing[i, a, b] = normal_relative_angle(torch.atan2(dx, dy) - t.heading[i, a])
        e.scan_distance[i, a, b] = torch.hypot(dx, dy)
        fixed += 1
    return fixed


class Tally:
    """Counts of compared / excluded battle-turns and of what the compared ones contained."""

    def __init__(self) -> None:
        self.compared = 0
        self.stale_scans = 0  # scans of stale boxes that the torch broad phase missed (see above)
        self.excluded: dict[str, int] = {}
        self.seen = dict.fromkeys(("wall", "ram", "bullet_hit", "bullet_bullet", "death", "scan", "zap", "fired"), 0)

    def count(self, e: TurnEvents, i: int) -> None:
        self.compared += 1
        self.seen["wall"] += int(e.wall_hit[i].sum())
        self.seen["ram"] += int((e.ram_victim[i] >= 0).sum())
        self.seen["bullet_hit"] += int((e.bullet_victim[i] >= 0).sum())
        self.seen["bullet_bullet"] += int((e.bullet_hit_bullet[i] >= 0).sum())
        self.seen["death"] += int(e.died[i].sum())
        self.seen["scan"] += int(e.scanned[i].sum())
        self.seen["zap"] += int(e.zapped[i].sum())
        self.seen["fired"] += int(e.fired[i].sum())


def compare_turn(s: ArenaState, c: Commands, tally: Tally) -> tuple[ArenaState, list[str]]:
    """One turn of every battle in both engines; returns the torch state and the failures."""
    t, e = step(s, c, validate=False)
    got_s, got_e = step_state(s, c)
    compared = []
    for i in range(s.num_battles):
        why = _order_sensitive(s, t, e, i)
        if why is not None:
            tally.excluded[why] = tally.excluded.get(why, 0) + 1
            continue
        tally.stale_scans += _exact_scans_for_stale_boxes(s, t, e, got_e, i)  # fixes e[i] only
        compared.append(i)
    state_diffs, event_diffs = _differences(t, got_s), _differences(e, got_e)
    failures = []
    for i in compared:
        d = {**state_diffs[i], **{"ev." + k: v for k, v in event_diffs[i].items()}}
        if d:
            failures.append(f"battle {i} turn {int(s.time[i]) + 1} round {int(s.round[i])}: {d}")
        tally.count(e, i)
    return t, failures


def _compare_random_battles(tally: Tally, num_battles: int, seed: int, turns: int, teams=None, width: int = 800,
                            height: int = 600) -> list[str]:  # fmt: skip
    """``compare_turn`` along random play in the torch engine (a new round every 50 turns); the failures."""
    kw = {} if teams is None else {"teams": teams}
    arena = Arena(ArenaConfig(num_battles=num_battles, seed=seed, width=width, height=height, **kw))
    state = arena.reset()
    pool = random_commands(
        num_battles, arena.config.num_robots, torch.Generator().manual_seed(seed), "cpu", torch.float64
    )
    failures = []
    for turn in range(turns):
        state, bad = compare_turn(state, pool[turn % len(pool)], tally)
        failures += bad
        if turn % 50 == 49:
            state = arena.next_round(state)
    return failures


@pytest.mark.slow
def test_random_battles_agree_turn_by_turn():
    """Random battles (10 robots, two teams of five with leaders, and free-for-all on a small field)."""
    tally, failures = Tally(), []
    for kw in (dict(num_battles=12, seed=1, turns=300), dict(num_battles=8, seed=2, turns=250, teams=list(range(10)),
                                                                width=400, height=400)):  # fmt: skip
        failures += _compare_random_battles(tally, **kw)
    assert not failures, f"{len(failures)} battle-turns differ; first: {failures[:3]}"
    total = tally.compared + sum(tally.excluded.values())
    assert tally.compared > 0.8 * total, (tally.compared, tally.excluded)
    for what in ("wall", "ram", "bullet_hit", "death", "scan", "fired"):
        assert tally.seen[what] > 0, (what, tally.seen)
    print(f"compared {tally.compared} of {total}; excluded {tally.excluded}; seen {tally.seen}; "
          f"stale-box scans the torch broad phase missed: {tally.stale_scans}")  # fmt: skip


@pytest.mark.slow
def test_seeded_scenes_agree_turn_by_turn():
    """The scenes of tests/arena/test_differential.py: contacts, grazes, walls, crowds, crossings."""
    tally, failures = Tally(), []
    scenes = make_scenes(12, seed=20261212, turns=40)
    by_n: dict[int, list[dict]] = {}
    for sc in scenes:
        by_n.setdefault(len(sc["robots"]), []).append(sc)
    for group in by_n.values():
        s = build(group)
        per_scene = [scene_commands(sc) for sc in group]
        for turn in range(group[0]["turns"]):
            c = _cat_commands([p[turn] for p in per_scene])
            s, bad = compare_turn(s, c, tally)
            failures += bad
    assert not failures, f"{len(failures)} battle-turns differ; first: {failures[:3]}"
    total = tally.compared + sum(tally.excluded.values())
    assert tally.compared > 0.7 * total, (tally.compared, tally.excluded)
    for what in ("wall", "ram", "bullet_hit", "bullet_bullet", "scan"):
        assert tally.seen[what] > 0, (what, tally.seen)
    print(f"compared {tally.compared} of {total}; excluded {tally.excluded}; seen {tally.seen}; "
          f"stale-box scans the torch broad phase missed: {tally.stale_scans}")  # fmt: skip


# --- hand-made scenes where the sequential order matters -----------------------------------------


def _run(state: ArenaState, cmd: Commands, turns: int = 1):
    events = []
    for k in range(turns):
        state, ev = step_state(state, cmd if k == 0 else Commands.idle(state.num_battles, state.num_robots))
        events.append(ev)
    return state, events


def test_two_moving_robots_ram_in_index_order():
    """Robot 0 drives up to robot 1, which drives away: 0 moves first and tests 1's OLD box (ram);
    then 1 moves away and is tested against 0's box (no ram by 1)."""
    s = scene([(100.0, 300.0, 90.0), (140.0, 300.0, 90.0)])
    s = s.replace(velocity=torch.tensor([[8.0, 1.0]], dtype=torch.float64))
    c = named_commands(2, distance={0: 100.0, 1: 100.0})
    t, (e,) = _run(s, c)
    assert int(e.ram_victim[0, 0]) == 1 and int(e.ram_victim[0, 1]) == -1
    assert float(t.x[0, 0]) == 100.0  # moved back
    assert float(t.x[0, 1]) == 142.0  # robot 1 accelerated to 2 and moved on
    assert float(t.energy[0, 0]) == pytest.approx(99.4) and float(t.energy[0, 1]) == pytest.approx(99.4)
    # the other order: robot 1 behind robot 0 drives into it; 0 has moved away first: no ram
    s2 = scene([(140.0, 300.0, 90.0), (100.0, 300.0, 90.0)])
    s2 = s2.replace(velocity=torch.tensor([[1.0, 8.0]], dtype=torch.float64))
    t2, (e2,) = _run(s2, named_commands(2, distance={0: 100.0, 1: 100.0}))
    # 0 moves to 142 (box 124..160); 1 moves to 108 (box 90..126): overlap with 0's NEW box: ram
    assert int(e2.ram_victim[0, 1]) == 0
    # torch tests 1 against 0's old box (122..158) too: both see the overlap here
    _, te = step(s2, named_commands(2, distance={0: 100.0, 1: 100.0}))
    assert int(te.ram_victim[0, 1]) == 0


def test_bullet_passes_a_robot_killed_by_an_earlier_bullet():
    """Two bullets of robot 0 fly north along x = 300; the first (slot 0) kills robot 1, the second
    (slot 1) crosses robot 1's box and robot 2's: robot 1 is dead, so it hits robot 2."""
    s = scene([(100.0, 100.0, 0.0), (300.0, 300.0, 0.0), (300.0, 340.0, 0.0)])  # boxes y 282..318, 322..358
    s = s.replace(energy=torch.tensor([[100.0, 3.0, 100.0]], dtype=torch.float64))
    ba = s.bullet_active.clone()
    bx, by, bh, bp = s.bullet_x.clone(), s.bullet_y.clone(), s.bullet_heading.clone(), s.bullet_power.clone()
    for k, y0, power in ((0, 300.0, 1.0), (1, 305.0, 0.1)):  # 300 -> 317; 305 -> 324.7
        ba[0, k], bx[0, k], by[0, k], bh[0, k], bp[0, k] = True, 300.0, y0, 0.0, power
    s = s.replace(bullet_active=ba, bullet_x=bx, bullet_y=by, bullet_last_x=bx.clone(), bullet_last_y=by.clone(),
                  bullet_heading=bh, bullet_power=bp)  # fmt: skip
    t, (e,) = _run(s, Commands.idle(1, 3))
    assert int(e.bullet_victim[0, 0]) == 1 and bool(e.died[0, 1])
    assert int(e.bullet_victim[0, 1]) == 2  # Robocode: robot 1 is dead, the bullet tests robot 2
    assert float(e.bullet_hit_energy[0, 0]) == 0.0 and float(e.bullet_hit_energy[0, 1]) == 99.6
    assert float(t.energy[0, 2]) == 99.6 and float(t.energy[0, 0]) == 100.0 + 3.0 + 0.30000000000000004
    _, te = step(s, Commands.idle(1, 3))
    assert int(te.bullet_victim[0, 1]) == -1  # the torch engine lets it fly on


def test_bullet_bullet_uses_the_latest_segment():
    """Bullet 0 (slot 0) is updated first and crosses bullet 1's PREVIOUS segment: they collide
    (Robocode, update order 0 then 1); bullet 1 reports its reset position lastX of the turn before."""
    s = scene([(60.0, 60.0, 0.0), (740.0, 540.0, 0.0)])
    per = s.bullets_per_robot
    ba, bx, by, bh, bp, lx, ly = (t.clone() for t in (s.bullet_active, s.bullet_x, s.bullet_y, s.bullet_heading,
                                                       s.bullet_power, s.bullet_last_x, s.bullet_last_y))  # fmt: skip
    # bullet 0 flies east along y = 300 from x = 383 (17 px/turn): this turn 383 -> 400
    ba[0, 0], bx[0, 0], by[0, 0], bh[0, 0], bp[0, 0] = True, 383.0, 300.0, math.pi / 2, 1.0
    lx[0, 0], ly[0, 0] = 366.0, 300.0
    # bullet 1 (robot 1) flies north along x = 390: last turn 290 -> 307 (crossing y = 300), now at 307
    k1 = per
    ba[0, k1], bx[0, k1], by[0, k1], bh[0, k1], bp[0, k1] = True, 390.0, 307.0, 0.0, 1.0
    lx[0, k1], ly[0, k1] = 390.0, 290.0
    s = s.replace(bullet_active=ba, bullet_x=bx, bullet_y=by, bullet_last_x=lx, bullet_last_y=ly,
                  bullet_heading=bh, bullet_power=bp)  # fmt: skip
    t, (e,) = _run(s, Commands.idle(1, 2))
    assert int(e.bullet_hit_bullet[0, 0]) == k1 and int(e.bullet_hit_bullet[0, k1]) == 0
    assert (float(e.bullet_x[0, 0]), float(e.bullet_y[0, 0])) == (383.0, 300.0)  # reset to its own last
    assert (float(e.bullet_x[0, k1]), float(e.bullet_y[0, k1])) == (390.0, 290.0)  # lastX of the turn before
    assert not bool(t.bullet_active[0, 0]) and not bool(t.bullet_active[0, k1])
    _, te = step(s, Commands.idle(1, 2))
    assert int(te.bullet_hit_bullet[0, 0]) == -1  # torch: both this turn's segments, they do not cross


def test_rammed_robot_zapped_after_its_own_move():
    """With the zap on, robot 0 is zapped right after its move, before robot 1 rams it; energies
    change one at a time: 0.2 -> 0.1 (zap) -> 0 (ram: killed, Robocode's ``energy == 0`` test)."""
    s = scene([(100.0, 300.0, 90.0), (60.0, 300.0, 90.0)], inactivity=0)
    s = s.replace(
        energy=torch.tensor([[0.7, 100.0]], dtype=torch.float64),
        velocity=torch.tensor([[0.0, 8.0]], dtype=torch.float64),
        inactive_turn_count=torch.tensor([5]),
    )
    t, (e,) = _run(s, named_commands(2, distance={1: 100.0}))
    assert bool(e.zapped[0, 0]) and int(e.ram_victim[0, 1]) == 0
    # 0.7 - 0.1 = 0.6 (zap), then - 0.6 (ram): below 0.01 -> 0 and killed
    assert bool(e.died[0, 0]) and not bool(t.alive[0, 0])


def test_leader_death_penalty_hits_teammates_alive_then():
    """A leader killed by a bullet: its living teammate loses 30 at once, before later bullets."""
    s = scene([(100.0, 100.0, 0.0), (400.0, 300.0, 0.0), (600.0, 300.0, 0.0)], teams=[0, 0, 1],
              leaders=[True, False, False])  # fmt: skip
    s = s.replace(energy=torch.tensor([[2.0, 50.0, 100.0]], dtype=torch.float64))
    per = s.bullets_per_robot
    ba, bx, by, bh, bp = (
        t.clone() for t in (s.bullet_active, s.bullet_x, s.bullet_y, s.bullet_heading, s.bullet_power)
    )
    k = 2 * per  # robot 2's bullet, flying south into robot 0 (box 82..118)
    ba[0, k], bx[0, k], by[0, k], bh[0, k], bp[0, k] = True, 100.0, 125.0, math.pi, 1.0
    s = s.replace(bullet_active=ba, bullet_x=bx, bullet_y=by, bullet_last_x=bx.clone(), bullet_last_y=by.clone(),
                  bullet_heading=bh, bullet_power=bp)  # fmt: skip
    t, (e,) = _run(s, Commands.idle(1, 3))
    assert bool(e.died[0, 0]) and float(t.energy[0, 1]) == 20.0 and float(t.energy[0, 2]) == 103.0


# --- independence, determinism, invariants ------------------------------------------------------


def _kernel_run(num_battles: int, seed: int, turns: int, battle_ids=None):
    """``turns`` turns of the parallel kernels with random commands; the states and events of every turn."""
    arena = Arena(ArenaConfig(num_battles=num_battles, seed=seed))
    state = arena.reset()
    if battle_ids is not None:
        state = state.replace(battle_id=torch.as_tensor(battle_ids))
    st = layout.arena_arrays(state)
    n, k = st.x.shape[1], st.bullet_active.shape[1]
    pool = [
        layout.command_arrays(c)
        for c in random_commands(num_battles, n, torch.Generator().manual_seed(seed), "cpu", torch.float64)
    ]
    ev = layout.empty_events(num_battles, n, k)
    scratch = make_scratch(num_battles, n, k)
    nan = np.full((num_battles, n, 3), np.nan)
    start_rounds(st, np.ones(num_battles, dtype=np.bool_), nan, False)
    out = []
    for turn in range(turns):
        step_battles(st, pool[turn % len(pool)], ev, scratch)
        out.append(([a.copy() for a in st], [a.copy() for a in ev]))
        done = st.round_over & (st.time >= st.decided_turn + st.round_tail_turns)
        if done.any():
            start_rounds(st, done, nan, False)
    return out


def _rows(run, rows):
    return [([a[rows] for a in s], [a[rows] for a in e]) for s, e in run]


def _identical(a, b) -> bool:
    return all(
        np.array_equal(x, y, equal_nan=True)
        for (sa, ea), (sb, eb) in zip(a, b, strict=True)
        for x, y in zip(sa + ea, sb + eb, strict=True)
    )


def test_batch_thread_independence_and_determinism():
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        batch = _kernel_run(7, seed=5, turns=200)
        again = _kernel_run(7, seed=5, turns=200)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = _kernel_run(7, seed=5, turns=200)
    finally:
        numba.set_num_threads(threads)
    assert _identical(batch, again)
    assert _identical(batch, two)
    # battle 3 alone (same battle id, same commands) == battle 3 in the batch of 7
    arena_cmds = random_commands(7, 10, torch.Generator().manual_seed(5), "cpu", torch.float64)
    st = layout.arena_arrays(Arena(ArenaConfig(num_battles=7, seed=5)).reset())
    alone_state = layout.tensors_of(st, ArenaState).index(slice(3, 4))
    st1 = layout.arena_arrays(alone_state)
    pool = [
        layout.command_arrays(Commands(**{f.name: getattr(c, f.name)[3:4] for f in fields(Commands)}))
        for c in arena_cmds
    ]
    ev = layout.empty_events(1, 10, st1.bullet_active.shape[1])
    scratch = make_scratch(1, 10, st1.bullet_active.shape[1])
    nan = np.full((1, 10, 3), np.nan)
    start_rounds(st1, np.ones(1, dtype=np.bool_), nan, False)
    alone = []
    for turn in range(200):
        step_battles(st1, pool[turn % len(pool)], ev, scratch)
        alone.append(([a.copy() for a in st1], [a.copy() for a in ev]))
        done = st1.round_over & (st1.time >= st1.decided_turn + st1.round_tail_turns)
        if done.any():
            start_rounds(st1, done, nan, False)
    assert _identical(alone, _rows(batch, slice(3, 4)))
    assert sum(int(e[EV_FIRED].sum()) for _, e in alone) > 0


EV_FIRED = layout.EVENT_FIELDS.index("fired")


def test_invariants_over_random_play():
    run = _kernel_run(16, seed=9, turns=600)
    names = layout.ARENA_FIELDS
    ix, iy, ie = names.index("x"), names.index("y"), names.index("energy")
    deaths = 0
    for s, e in run:
        for a in s:
            if a.dtype == np.float64:
                assert not np.isnan(a).any()
        assert (s[ix] >= 18.0).all() and (s[iy] >= 18.0).all()
        assert (s[ix] <= 800.0 - 18.0).all() and (s[iy] <= 600.0 - 18.0).all()
        assert (s[ie] >= 0).all()
        deaths += int(e[layout.EVENT_FIELDS.index("died")].sum())
    assert deaths > 0
