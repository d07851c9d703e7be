"""The compiled scalar rules against their torch twins on grids of inputs (bit for bit where the
torch rule is elementwise; ``atan2`` is fdlibm in one and SLEEF in the other, so 1 ulp there)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
import torch

from paltorch.arena import angles as tang
from paltorch.arena import geometry as tgeo
from paltorch.arena.rules import bullets as tb
from paltorch.arena.rules import collisions as tc
from paltorch.arena.rules import energy as te
from paltorch.arena.rules import movement as tm
from paltorch.arena.rules import radar as tr
from paltorch.compiled.arena import angles as cang
from paltorch.compiled.arena import geometry as cgeo
from paltorch.compiled.arena.rules import bullets as cb
from paltorch.compiled.arena.rules import collisions as cc
from paltorch.compiled.arena.rules import energy as ce
from paltorch.compiled.arena.rules import movement as cm
from paltorch.compiled.arena.rules import radar as cr

f64 = torch.float64


def _t(values) -> torch.Tensor:
    return torch.tensor(values, dtype=f64)


def _same(a: float, b: float) -> bool:
    """Bit for bit (NaN equals NaN; -0.0 equals 0.0 only if both have the same sign)."""
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))


VELOCITIES = [-8.0, -7.5, -2.0, -1.0, -0.5, -0.0, 0.0, 0.25, 0.75, 1.0, 2.0, 2.5, 6.0, 8.0]
DISTANCES = [-math.inf, -200.0, -3.5, -1.0, -0.0, 0.0, 0.3, 1.0, 3.5, 7.0, 20.0, 200.0, 1e6, math.inf, math.nan]
MAX_VELOCITIES = [0.0, 2.5, 8.0]


def _around(values) -> list[float]:
    """Each value, its neighbours one ulp away and its negation."""
    out = []
    for v in values:
        for w in (v, -v):
            out += [w, math.nextafter(w, -math.inf), math.nextafter(w, math.inf)]
    return out


ANGLE_EDGES = _around([0.0, 1e-300, 1e-17, 1.0, math.pi / 2, math.pi, 3.0, 2 * math.pi, 7.0, 4 * math.pi, 180.0,
                       360.0, 720.0, 1e6, 1e300, math.inf]) + [math.nan]  # fmt: skip


def test_angle_normalisations_bit_for_bit():
    """The compiled angles skip libm's fmod inside (-m, m): the same bits as torch.fmod everywhere,
    at the interval's ends, one ulp inside and outside them, for -0.0, infinities and NaN."""
    rng = random.Random(7)
    values = (
        ANGLE_EDGES + [rng.uniform(-20.0, 20.0) for _ in range(2000)] + [rng.uniform(-1e4, 1e4) for _ in range(500)]
    )
    for name in ("normal_absolute_angle", "normal_relative_angle", "normal_relative_angle_degrees",
                 "normal_near_absolute_angle"):  # fmt: skip
        expected = getattr(tang, name)(_t(values)).tolist()
        got = [getattr(cang, name)(v) for v in values]
        bad = [(v, g, e) for v, g, e in zip(values, got, expected, strict=True) if not _same(g, e)]
        assert not bad, (name, bad[:5])


def test_movement_rules_bit_for_bit():
    for v in VELOCITIES:
        for mtr in (0.0, 0.05, tm.MAX_TURN_RATE_RADIANS):
            assert _same(cm.turn_rate(v, mtr), float(tm.turn_rate(_t([v]), _t([mtr]))[0]))
        assert _same(cm.distance_to_stop(v), float(tm.distance_to_stop(_t([v]))[0]))
        assert _same(cm.max_decel(abs(v)), float(tm.max_decel(_t([abs(v)]))[0]))
        for d in DISTANCES:
            if d >= 0:
                assert _same(cm.speed_for_distance(d), float(tm.speed_for_distance(_t([d]))[0])), d
            for vmax in MAX_VELOCITIES:
                if not math.isnan(d):
                    got = cm.new_velocity(v, d, vmax)
                    assert _same(got, float(tm.new_velocity(_t([v]), _t([d]), _t([vmax]))[0])), (v, d, vmax)
                for od in (False, True):
                    heading = 0.7
                    want = tm.move(_t([100.0]), _t([200.0]), _t([heading]), _t([v]), _t([d]), _t([vmax]),
                                   torch.tensor([od]), torch.tensor([True]))  # fmt: skip
                    got = cm.move(100.0, 200.0, heading, v, d, vmax, od)
                    for g, w in zip(got, want, strict=True):
                        assert _same(float(g), float(w[0])), (v, d, vmax, od, got, want)


def test_turn_rules_bit_for_bit():
    r = random.Random(1)
    remainders = [0.0, -0.0, 0.01, -0.01, 0.2, -0.2, 0.35, -0.35, 0.8, -0.8, 3.0, math.inf, -math.inf]
    for _ in range(300):
        h, g, rd = (r.choice([0.0, r.uniform(0, 2 * math.pi), 2 * math.pi - 1e-7, 1e-7]) for _ in range(3))
        body, gun, rad = (r.choice(remainders) for _ in range(3))
        v, mtr = r.choice(VELOCITIES), r.choice([0.0, 0.1, tm.MAX_TURN_RATE_RADIANS])
        ag, ar, blocked = r.random() < 0.5, r.random() < 0.5, r.random() < 0.2
        got = cm.turn_body(h, g, rd, body, gun, rad, v, mtr, ag, ar, blocked)
        want = tm.turn_body(*(_t([a]) for a in (h, g, rd, body, gun, rad, v, mtr)),
                            torch.tensor([ag]), torch.tensor([ar]), torch.tensor([blocked]))  # fmt: skip
        assert all(_same(a, float(b[0])) for a, b in zip(got, want, strict=True)), (got, want)
        got = cm.turn_gun(g, rd, gun, rad, ar)
        want = tm.turn_gun(_t([g]), _t([rd]), _t([gun]), _t([rad]), torch.tensor([ar]))
        assert all(_same(a, float(b[0])) for a, b in zip(got, want, strict=True))
        got = cm.turn_radar(rd, rad)
        want = tm.turn_radar(_t([rd]), _t([rad]))
        assert all(_same(a, float(b[0])) for a, b in zip(got, want, strict=True))


def test_bullet_and_energy_rules_bit_for_bit():
    powers = [0.0, 0.01, 0.05, 0.1, 0.5, 1.0, 1.0000001, 2.0, 2.5, 3.0, 5.0]
    for p in powers:
        for fn, tfn in ((cb.bullet_speed, tb.bullet_speed), (cb.bullet_damage, tb.bullet_damage),
                        (cb.bullet_hit_bonus, tb.bullet_hit_bonus), (cb.gun_heat, tb.gun_heat)):  # fmt: skip
            assert _same(fn(p), float(tfn(_t([p]))[0]))
        for e in (0.0, 0.01, 0.05, 1.0, 100.0):
            assert _same(cb.fire_power(p, e), float(tb.fire_power(_t([p]), _t([e]))[0]))
    for heat in (0.0, 2.7755575615628914e-17, 0.1, 0.30000000000000004, 3.0):
        assert _same(cb.cool_guns(heat, 0.1), float(tb.cool_guns(_t([heat]), _t([0.1]))[0]))
    for e in (0.0, 0.005, 0.0099999, 0.01, 0.05, 0.1, 0.15, 0.2, 100.0):
        got, z = ce.clamp_disabled(e)
        want, wz = te.clamp_disabled(_t([e]))
        assert _same(got, float(want[0])) and z == bool(wz[0])
        got = ce.zap(e)
        want = te.zap(_t([e]), torch.tensor([True]))
        assert _same(got[0], float(want[0][0])) and got[1] == bool(want[1][0]) and got[2] == bool(want[2][0])
    r = random.Random(2)
    for _ in range(500):
        ie, loss = r.choice([0.0, 9.9, 9.999999999999998, r.uniform(0, 10)]), r.choice([0.0, 0.1, 3.0, 10.0, 37.3])
        got = ce.account_activity(ie, loss)
        want = te.account_activity(_t([ie]), _t([loss]))
        assert _same(got[0], float(want[0][0])) and got[1] == bool(want[1][0])


def test_segments_walls_and_bearings_bit_for_bit():
    r = random.Random(3)
    for _ in range(2000):
        pts = [r.choice([0.0, 10.0, 20.0, r.uniform(0, 20)]) for _ in range(8)]
        assert cb.segments_cross(*pts) == bool(tb.segments_cross(*(_t([p]) for p in pts))[0]), pts
    for x in (-1.0, 2.9, 3.0, 3.0001, 400.0, 796.9999, 797.0, 801.0):
        for y in (2.0, 3.0, 300.0, 597.0, 598.0):
            want = bool(tb.bullets_hit_walls(_t([x]), _t([y]), _t([800.0]), _t([600.0]), torch.tensor([True]))[0])
            assert cb.bullets_hit_walls(x, y, 800.0, 600.0) == want
    for _ in range(200):
        h, vh = r.uniform(0, 2 * math.pi), r.uniform(0, 2 * math.pi)
        assert _same(cb.hit_by_bullet_bearing(h, vh), float(tb.hit_by_bullet_bearing(_t([h]), _t([vh]))[0]))


def test_hit_walls_bit_for_bit():
    r = random.Random(4)
    headings = [0.0, math.pi / 2, math.pi, 1.5 * math.pi, math.pi / 4, 2.3, 5.9, 1e-9]
    for _ in range(600):
        w, h = r.choice([(800.0, 600.0), (400.0, 400.0)])
        x = r.choice([17.0, 18.0, 10.0, w - 17.5, w - 18.0, r.uniform(0, w)])
        y = r.choice([17.0, 18.0, 12.0, h - 17.5, h - 18.0, r.uniform(0, h)])
        hd, v = r.choice(headings), r.choice(VELOCITIES)
        got = cc.hit_walls(x, y, hd, v, w, h)
        want = tc.hit_walls(_t([[x]]), _t([[y]]), _t([[hd]]), _t([[v]]), _t([[w]]), _t([[h]]), torch.tensor([[True]]))
        assert all(_same(float(a), float(b[0, 0])) for a, b in zip(got, want, strict=True)), (x, y, hd, v, got)
    for v in VELOCITIES:
        assert _same(cc.wall_hit_damage(v), float(tc.wall_hit_damage(_t([v]))[0]))


def _box_cases(r: random.Random, n: int):
    for _ in range(n):
        bx = float(tgeo.box_corner(_t([r.uniform(100, 700)]))[0])
        by = float(tgeo.box_corner(_t([r.uniform(100, 500)]))[0])
        yield bx, by


def test_box_geometry_bit_for_bit():
    r = random.Random(5)
    for c in (0.1, 18.0, 382.00001, 282.00002, 799.999999, 1234.56789):
        assert cgeo.box_corner(c) == float(tgeo.box_corner(_t([c]))[0])
    for bx, by in _box_cases(r, 300):
        for _ in range(5):
            ox = bx + r.choice([-36.0, -35.99999, 0.0, 35.999, 36.0, r.uniform(-40, 40)])
            oy = by + r.choice([-36.0, 0.0, 36.0, r.uniform(-40, 40)])
            assert cgeo.boxes_intersect(bx, by, ox, oy) == bool(
                tgeo.boxes_intersect(*(_t([v]) for v in (bx, by, ox, oy)))[0]
            )
            px, py = bx + r.choice([0.0, 36.0, r.uniform(-1, 37)]), by + r.choice([0.0, 36.0, r.uniform(-1, 37)])
            assert cgeo.box_contains(bx, by, px, py) == bool(tgeo.box_contains(*(_t([v]) for v in (bx, by, px, py)))[0])
            # segments grazing corners and edges
            cx, cy = bx + r.choice([0.0, 36.0]), by + r.choice([0.0, 36.0])
            hd = r.uniform(0, 2 * math.pi)
            d = r.choice([0.0, 1e-9, -1e-9, 1e-5, -1e-5, 0.5])
            px, py = cx + d * math.cos(hd), cy - d * math.sin(hd)
            x1, y1 = px - 20 * math.sin(hd), py - 20 * math.cos(hd)
            x2, y2 = px + r.uniform(-5, 15) * math.sin(hd), py + r.uniform(-5, 15) * math.cos(hd)
            want = bool(tgeo.intersects_line(*(_t([v]) for v in (bx, by, x1, y1, x2, y2)))[0])
            assert cgeo.intersects_line(bx, by, x1, y1, x2, y2) == want, (bx, by, x1, y1, x2, y2)


def test_pie_arc_intersects_box_as_torch():
    """Arc2D.intersects plus the start line, on random scanner / target pairs and sweeps."""
    r = random.Random(6)
    count = 0
    for bx, by in _box_cases(r, 1500):
        cx, cy = r.uniform(0, 800), r.uniform(0, 600)
        if r.random() < 0.3:  # far targets, near the 1200 px edge
            cx = bx + 18 + r.choice([-1, 1]) * r.uniform(1150, 1230)
        last = r.uniform(0, 2 * math.pi)
        new = r.choice([last, (last + r.uniform(-1.4, 1.4)) % (2 * math.pi), (last + math.pi) % (2 * math.pi)])
        start, extent = cr.scan_sweep(last, new)
        ts, te_ = tr.scan_sweep(_t([last]), _t([new]))
        assert _same(start, float(ts[0])) and _same(extent, float(te_[0]))
        arc = cgeo.pie_arc(cx, cy, 1200.0, start, extent)
        tarc = tgeo.PieArc(_t([cx]), _t([cy]), 1200.0, ts, te_)
        line = cgeo.pie_start_line_touches(arc, bx, by)
        assert line == bool(tarc.start_line_touches(_t([bx]), _t([by]))[0])
        got = line or cgeo.pie_intersects_box(arc, bx, by, line)
        want = bool(line or tarc.intersects_box(_t([bx]), _t([by]))[0])
        assert got == want, (cx, cy, bx, by, last, new)
        count += got
    assert 100 < count < 1400


def _sector_box(r: random.Random, cx: float, cy: float, last: float, sweep: float) -> tuple[float, float]:
    """A float32 box corner near the sector's decisive places: a ray (its centre about a half diagonal
    plus the margin off it), the 1200 px edge, or anywhere."""
    mode = r.random()
    if mode < 0.5:
        h = r.choice([last, last + sweep])
        along = r.uniform(-50.0, 1250.0)
        off = r.choice([-1.0, 1.0]) * (cr._CLEAR + r.choice([-1.0, 1.0]) * 10.0 ** r.uniform(-4, 1))
        px, py = along * math.sin(h) + off * math.cos(h), along * math.cos(h) - off * math.sin(h)
    elif mode < 0.75:
        h = last + r.uniform(-0.2, 1.2) * sweep
        rho = r.choice([cr._INNER, cr._REACH]) + r.choice([-1.0, 1.0]) * 10.0 ** r.uniform(-4, 1.5)
        px, py = rho * math.sin(h), rho * math.cos(h)
    else:
        px, py = r.uniform(-1300.0, 1300.0), r.uniform(-1300.0, 1300.0)
    return float(np.float32(cx + px - 18.0)), float(np.float32(cy + py - 18.0))


def test_sector_verdict_never_contradicts_the_exact_scan_test():
    """The radar's early rejections and acceptance (``sector_verdict`` on ``sector_rays``) agree with the
    exact test wherever they decide: random scanners and sweeps (0, tiny, up to pi, both signs), boxes
    crowded around the rays and the 1200 px edge; each verdict decides thousands of cases."""
    r = random.Random(11)
    decided = {cr.OUTSIDE: 0, cr.INSIDE: 0, cr.UNDECIDED: 0}
    for _ in range(30000):
        cx, cy = r.uniform(0.0, 800.0), r.uniform(0.0, 600.0)
        last = r.uniform(0.0, 2 * math.pi)
        turn = r.choice([0.0, 1e-9, -1e-9, r.uniform(-0.8, 0.8), r.uniform(-math.pi, math.pi), math.pi])
        new = (last + turn) % (2 * math.pi)
        sweep = cr._sweep(last, new)
        start, extent = cr.scan_sweep(last, new)
        arc = cgeo.pie_arc(cx, cy, 1200.0, start, extent)
        rays = cr.sector_rays(arc, sweep)
        bx, by = _sector_box(r, cx, cy, last, sweep)
        verdict = cr.sector_verdict(bx + 18.0 - cx, by + 18.0 - cy, *rays)
        decided[verdict] += 1
        if verdict != cr.UNDECIDED:
            assert cr.scan_hits_box(arc, bx, by) == (verdict == cr.INSIDE), (cx, cy, bx, by, last, new)
    assert min(decided.values()) > 2000, decided


@pytest.mark.parametrize("start,extent,angle", [(0.0, 90.0, 45.0), (350.0, 20.0, 5.0), (10.0, -20.0, 355.0),
                                                  (10.0, -20.0, 15.0), (0.0, 0.0, 0.0), (90.0, 360.0, 1.0)])  # fmt: skip
def test_arc_contains_angle(start, extent, angle):
    want = bool(tgeo.arc_contains_angle(_t([start]), _t([extent]), angle)[0])
    assert cgeo.arc_contains_angle(start, extent, angle) == want


def test_place_bullets_first_free_slot():
    active = np.zeros((1, 6), dtype=np.bool_)
    active[0, [0, 1, 3]] = True  # robot 0 owns 0..2, robot 1 owns 3..5
    assert cb.place_bullets(0, active, 0, 3) == 2
    assert cb.place_bullets(0, active, 1, 3) == 4
    active[0, 2] = True
    assert cb.place_bullets(0, active, 0, 3) == -1
