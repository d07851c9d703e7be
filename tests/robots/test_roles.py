"""Role actions of Tables 3-5 on drawn scenes: targets, radar, moves, aims, completions, terminals."""

from __future__ import annotations

import math

import pytest
import torch

from paltorch.arena import Commands, step
from paltorch.arena.angles import normal_relative_angle
from paltorch.robots.programs import PalPrograms
from paltorch.robots.roles import commander, driver, gunner
from paltorch.robots.tactics import Tactics
from tests.robots.scenes import knowing, spread_out, two_teams

T = Tactics()


def full(value: int) -> torch.Tensor:
    return torch.full((1, 10), value)


class TestCommander:
    def test_closest_known_enemy(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (700.0, 100.0), (0, 6): (300.0, 120.0), (0, 1): (110.0, 110.0)})  # 1 is a teammate
        assert commander.choose_target(full(commander.CLOSEST_ENEMY), p, s)[0, 0] == 6

    def test_no_enemy_known_means_no_target(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 1): (110.0, 110.0)})
        for a in range(commander.NUM_ACTIONS):
            assert commander.choose_target(full(a), p, s)[0, 0] == -1

    def test_help_request_target_and_its_fallback(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (700.0, 100.0), (0, 6): (300.0, 120.0)})
        p.urgent_attacker[0, 0] = 5
        assert commander.choose_target(full(commander.HELP_ATTACKER), p, s)[0, 0] == 5
        p.urgent_attacker[0, 0] = 8  # unknown to robot 0: closest known enemy instead
        assert commander.choose_target(full(commander.HELP_ATTACKER), p, s)[0, 0] == 6

    def test_last_shooter(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (700.0, 100.0), (0, 6): (300.0, 120.0)})
        p.last_shooter[0, 0] = 5
        assert commander.choose_target(full(commander.LAST_SHOOTER), p, s)[0, 0] == 5

    def test_teammates_target_by_count_then_recency(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (700.0, 100.0), (0, 6): (300.0, 120.0), (0, 7): (650.0, 300.0)})
        # teammates 1 and 2 named 7, teammate 3 named 5 more recently: 7 wins on count
        p.named_target[0, 0, 1:4] = torch.tensor([7, 7, 5])
        p.named_time[0, 0, 1:4] = torch.tensor([3, 4, 9])
        assert commander.most_named_target(p, s)[0, 0] == 7
        # a tie (one each): the most recent, 5
        p.named_target[0, 0, 2] = -1
        assert commander.most_named_target(p, s)[0, 0] == 5
        assert commander.choose_target(full(commander.TEAMMATES_TARGET), p, s)[0, 0] == 5

    def test_radar_lock_overshoots_and_sweep_spins(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (100.0 + 300.0, 100.0 + 300.0)})  # 45 degrees right of north
        turn = commander.radar_turn(full(5), torch.ones(1, 10, dtype=torch.bool), p, s, T)
        assert float(turn[0, 0]) == pytest.approx(2.0 * math.radians(45.0))
        sweep = commander.radar_turn(full(5), torch.zeros(1, 10, dtype=torch.bool), p, s, T)
        assert math.isinf(float(sweep[0, 0]))

    def test_completion_after_turns_or_target_death(self):
        alive = torch.ones(1, 10, dtype=torch.bool)
        assert not commander.completed(full(15), full(5), alive, T)[0, 0]
        assert commander.completed(full(16), full(5), alive, T)[0, 0]
        alive[0, 5] = False
        assert commander.completed(full(1), full(5), alive, T)[0, 0]


class TestDriver:
    def _plan(self, action: int, p, s, u=(0.0, 0.0)):
        uniform = torch.tensor(u, dtype=torch.float64).expand(1, 10, 2)
        return driver.plan_move(full(action), p, s, T, uniform)

    def test_advance_and_retreat_headings(self):
        s = two_teams(spread_out())  # robot 0 at (100, 100), heading north
        p = knowing(s, {(0, 5): (400.0, 100.0), (0, 6): (400.0, 300.0)})  # mean (400, 200)
        toward = math.atan2(300.0, 100.0)
        turn, distance, idle = self._plan(driver.ADVANCE, p, s)
        assert float(turn[0, 0]) == pytest.approx(toward) and float(distance[0, 0]) == 100.0 and not idle[0, 0]
        turn, _, _ = self._plan(driver.RETREAT, p, s)
        assert float(turn[0, 0]) == pytest.approx(float(normal_relative_angle(torch.tensor(toward + math.pi))))

    def test_spread_out_away_from_teammates(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 1): (100.0, 200.0)})  # teammate north: go south
        turn, _, idle = self._plan(driver.SPREAD_OUT, p, s)
        assert abs(float(turn[0, 0])) == pytest.approx(math.pi) and not idle[0, 0]

    def test_nothing_known_means_do_not_move(self):
        s = two_teams(spread_out())
        p = knowing(s, {})
        for a in (driver.DO_NOT_MOVE, driver.ADVANCE, driver.RETREAT, driver.SPREAD_OUT):
            _, distance, idle = self._plan(a, p, s)
            assert idle[0, 0] and float(distance[0, 0]) == 0.0

    def test_random_move_uses_its_numbers(self):
        s = two_teams(spread_out())
        turn, distance, idle = self._plan(driver.RANDOM, knowing(s, {}), s, u=(0.25, 0.5))
        assert float(turn[0, 0]) == pytest.approx(math.pi / 2) and float(distance[0, 0]) == 125.0 and not idle[0, 0]

    def test_move_completes_when_done_or_on_a_wall(self):
        s = two_teams(spread_out())
        c = Commands.idle(1, 10)
        c.distance[0, 0], c.set_distance[0, 0] = 20.0, True
        busy = torch.zeros(1, 10, dtype=torch.bool)
        done_at = None
        for t in range(1, 20):
            s, ev = step(s, c if t == 1 else Commands.idle(1, 10))
            if driver.completed(full(t), busy, s, ev, T)[0, 0]:
                done_at = t
                break
        assert done_at is not None and float(s.distance_remaining[0, 0]) == 0.0
        # driving north into the wall at y = 600 - 18 ends the move by collision
        wall = two_teams([(100.0, 570.0, 0.0)] + spread_out()[1:])
        c.distance[0, 0] = 100.0
        hit = False
        for t in range(1, 10):
            wall, ev = step(wall, c if t == 1 else Commands.idle(1, 10))
            if ev.wall_hit[0, 0]:
                hit = bool(driver.completed(full(t), busy, wall, ev, T)[0, 0])
                break
        assert hit


class TestGunner:
    def test_lead_intercept_is_where_bullet_and_target_meet(self):
        x, y = torch.tensor([[0.0]], dtype=torch.float64), torch.tensor([[0.0]], dtype=torch.float64)
        tx, ty = torch.tensor([[0.0]], dtype=torch.float64), torch.tensor([[300.0]], dtype=torch.float64)
        heading = torch.tensor([[math.pi / 2]], dtype=torch.float64)  # moving east
        v = torch.tensor([[8.0]], dtype=torch.float64)
        ix, iy = gunner.intercept(x, y, tx, ty, heading, v, 11.0)
        t_hit = float(ix[0, 0]) / 8.0
        assert float(iy[0, 0]) == pytest.approx(300.0)
        assert math.hypot(float(ix[0, 0]), float(iy[0, 0])) == pytest.approx(11.0 * t_hit)

    def test_aim_points_per_action(self):
        s = two_teams(spread_out())
        p = knowing(s, {(0, 5): (400.0, 100.0), (0, 6): (400.0, 300.0)})
        target = full(-1)
        target[0, 0] = 5
        for action, (ax, ay) in ((gunner.FIRE_AT_TARGET, (400.0, 100.0)), (gunner.FIRE_AT_GROUP, (400.0, 200.0))):
            px, py, has = gunner.aim_point(full(action), target, p, s, T)
            assert has[0, 0] and (float(px[0, 0]), float(py[0, 0])) == pytest.approx((ax, ay))
        px, py, has = gunner.aim_point(full(gunner.LEAD_TARGET), target, p, s, T)  # at rest: lead = position
        assert has[0, 0] and (float(px[0, 0]), float(py[0, 0])) == pytest.approx((400.0, 100.0))
        _, _, has = gunner.aim_point(full(gunner.DO_NOT_FIRE), target, p, s, T)
        assert not has[0, 0]
        _, _, has = gunner.aim_point(full(gunner.FIRE_AT_TARGET), full(-1), p, s, T)
        assert not has[0, 0]

    def test_fires_only_when_cool_and_aimed(self):
        s = two_teams(spread_out())
        ax, ay = torch.full((1, 10), 100.0, dtype=torch.float64), torch.full((1, 10), 500.0, dtype=torch.float64)
        has = torch.ones(1, 10, dtype=torch.bool)
        fired = torch.zeros(1, 10, dtype=torch.bool)
        s.gun_heat[:] = 0.0
        turn, fire = gunner.gun_orders(ax, ay, has, fired, s, T)
        assert fire[0, 0] and float(turn[0, 0]) == pytest.approx(0.0)  # robot 0 aims due north already
        s.gun_heat[0, 0] = 0.1
        assert not gunner.gun_orders(ax, ay, has, fired, s, T)[1][0, 0]
        s.gun_heat[0, 0] = 0.0
        s.gun_heading[0, 0] = math.radians(3.0)
        assert not gunner.gun_orders(ax, ay, has, fired, s, T)[1][0, 0]
        assert not gunner.gun_orders(ax, ay, has, torch.ones_like(fired), s, T)[1][0, 0]


def _programs_scene(robots, gun_heat=0.0):
    s = two_teams(robots)
    s.gun_heat[:] = gun_heat
    programs = PalPrograms(1, 10, T, torch.float64, "cpu")
    return s, programs


def test_gunner_completes_when_its_bullet_hits():
    """Fire at a known target straight ahead: the action completes the turn the bullet hits, with
    the Eq. 2 reward e_end - e_begin + 16 (one hit: -3 fired, +9 back)."""
    robots = spread_out()
    robots[5] = (100.0, 300.0, 0.0)  # due north of robot 0 (its teammates moved aside)
    robots[1:5] = [(300.0, 100.0 + 100 * i, 0.0) for i in range(4)]
    s, prog = _programs_scene(robots)
    prog.perception = knowing(s, {(0, 5): (100.0, 300.0)})
    choose = {r: torch.zeros(1, 10, dtype=torch.bool) for r in ("commander", "driver", "gunner")}
    for r in choose:
        choose[r][0, 0] = True
    actions = {
        "commander": full(commander.CLOSEST_ENEMY),
        "driver": full(driver.DO_NOT_MOVE),
        "gunner": full(gunner.FIRE_AT_TARGET),
    }
    for _ in range(1, 30):
        c = prog.commands(s, actions, choose)
        s, ev = step(s, c)
        report = prog.after_turn(s, ev)
        choose = {r: torch.zeros(1, 10, dtype=torch.bool) for r in choose}
        if report.completed["gunner"][0, 0]:
            break
    assert ev.bullet_victim.eq(5).any(), "the action ended on the bullet's hit"
    assert not report.terminal["gunner"][0, 0]
    assert float(report.reward["gunner"][0, 0]) == pytest.approx(-3.0 + 9.0 + 16.0)
    assert report.choose["gunner"][0, 0]


def test_death_ends_every_running_action_as_terminal():
    s, prog = _programs_scene(spread_out(), gun_heat=3.0)
    choose = {r: torch.ones(1, 10, dtype=torch.bool) for r in ("commander", "driver", "gunner")}
    actions = {r: full(0) for r in choose}
    s, ev = step(s, prog.commands(s, actions, choose))
    s.energy[0, 3] = 0.0
    s.alive[0, 3] = False
    ev.died[0, 3] = True
    report = prog.after_turn(s, ev)
    for r in choose:
        assert report.completed[r][0, 3] and report.terminal[r][0, 3]
        assert not report.choose[r][0, 3]
        assert float(report.reward[r][0, 3]) == -100.0  # e_end = 0 for the dead
        assert not report.completed[r][0, 2]  # the others go on
