"""Perception: radar tracks, hits, messages (latency included) and every Table 2 value."""

from __future__ import annotations

import math

import pytest
import torch

from paltorch.arena import Commands, step
from paltorch.robots import comms
from paltorch.robots.perception import NUM_STATES, STATE_RADICES, Perception, observe, table2_state
from paltorch.robots.tactics import Tactics
from tests.robots.scenes import knowing, spread_out, tracks_of_all, two_teams

T = Tactics()


def index(low=0, big=0, requests=0, near=0, grouping=0) -> int:
    value = 0
    for v, radix in zip((low, big, requests, near, grouping), STATE_RADICES, strict=True):
        value = value * radix + v
    return value


def test_radices_give_72_states():
    assert math.prod(STATE_RADICES) == NUM_STATES == 72


def test_state_of_a_robot_that_knows_nothing():
    """No teammate known -> NearnessToTeam 2; fewer than 2 enemies -> NMEgrouping 0; never hit -> 0."""
    s = two_teams(spread_out())
    p = Perception.empty(1, 10, torch.float64)
    assert table2_state(p, s, T)[0, 0] == index(near=2)


@pytest.mark.parametrize(("energy", "low"), [(25.01, 0), (25.0, 1), (3.0, 1), (200.0, 0)])
def test_low_energy(energy, low):
    s = two_teams(spread_out())
    s.energy[0, 0] = energy
    p = Perception.empty(1, 10, torch.float64)
    assert table2_state(p, s, T)[0, 0] == index(low=low, near=2)


@pytest.mark.parametrize(("damage", "big"), [(0.0, 0), (9.99, 0), (10.0, 1), (16.0, 1)])
def test_big_damage(damage, big):
    s = two_teams(spread_out())
    p = Perception.empty(1, 10, torch.float64)
    p.last_damage[0, 0] = damage
    assert table2_state(p, s, T)[0, 0] == index(big=big, near=2)


@pytest.mark.parametrize(
    ("urgent_age", "normal_age", "requests"),
    [(None, None, 0), (None, 0, 1), (None, 19, 1), (None, 20, 0), (0, None, 2), (19, 0, 2), (20, 0, 1), (25, 30, 0)],
)
def test_target_requests_window(urgent_age, normal_age, requests):
    s = two_teams(spread_out())
    s.time[0] = 100
    p = Perception.empty(1, 10, torch.float64)
    if urgent_age is not None:
        p.urgent_time[0, 0] = 100 - urgent_age
    if normal_age is not None:
        p.normal_time[0, 0] = 100 - normal_age
    assert table2_state(p, s, T)[0, 0] == index(requests=requests, near=2)


@pytest.mark.parametrize(
    ("distances", "near"),
    [([150.0], 0), ([199.9], 0), ([200.0], 1), ([400.0], 1), ([400.1], 2), ([100.0, 500.0], 1), ([100.0, 800.0], 2)],
)
def test_nearness_to_team(distances, near):
    """Mean distance to the known living teammates' last known positions."""
    s = two_teams(spread_out())
    x0, y0 = float(s.x[0, 0]), float(s.y[0, 0])
    p = knowing(s, {(0, 1 + k): (x0 + d, y0) for k, d in enumerate(distances)})
    assert table2_state(p, s, T)[0, 0] == index(near=near)


def test_enemy_grouping_spread():
    s = two_teams(spread_out())
    # two enemies 398 px apart: spread = 199 -> 0; 402 px apart: 201 -> 1; one enemy -> 0
    for gap, grouping in ((398.0, 0), (402.0, 1)):
        p = knowing(s, {(0, 5): (400.0, 100.0), (0, 6): (400.0, 100.0 + gap)})
        assert table2_state(p, s, T)[0, 0] == index(near=2, grouping=grouping)
    p = knowing(s, {(0, 5): (400.0, 100.0)})
    assert table2_state(p, s, T)[0, 0] == index(near=2, grouping=0)


def test_observe_tracks_a_scanned_robot_and_drops_the_dead():
    """A radar sweep across robot 5 records its position, heading, velocity, energy and time."""
    robots = spread_out()
    robots[5] = (150.0, 350.0, 30.0)  # 0.197 rad right of north from robot 0: in a 0.3 rad sweep
    s = two_teams(robots)
    c = Commands.idle(1, 10)
    c.radar_turn[0, 0], c.set_radar_turn[0, 0] = 0.3, True
    s2, ev = step(s, c)
    assert ev.scanned[0, 0, 5]
    p = observe(Perception.empty(1, 10, torch.float64), s2, ev)
    assert p.known[0, 0, 5] and not p.known[0, 0, 6]
    assert float(p.x[0, 0, 5]) == pytest.approx(150.0, abs=1e-9)
    assert float(p.y[0, 0, 5]) == pytest.approx(350.0, abs=1e-9)
    assert float(p.heading[0, 0, 5]) == pytest.approx(math.radians(30.0))
    assert float(p.energy[0, 0, 5]) == 200.0 and int(p.seen_time[0, 0, 5]) == 1
    # robot 5 dies: the track goes (RobotDeathEvent)
    s2.alive[0, 5] = False
    p = observe(p, s2, step(s2, Commands.idle(1, 10))[1])
    assert not p.known[0, 0, 5]


def test_messages_sent_at_t_are_received_at_t_plus_1():
    """A target broadcast set at robot time 0 arrives in turn 1; the help request names the attacker."""
    s = two_teams(spread_out())
    c = Commands.idle(1, 10)
    c.message[0, 1] = int(comms.encode(torch.tensor(7), torch.tensor(8)))
    s1, ev1 = step(s, c)
    p = observe(Perception.empty(1, 10, torch.float64), s1, ev1)
    assert int(p.urgent_time[0, 0]) == 1 and int(p.urgent_attacker[0, 0]) == 8
    assert int(p.normal_time[0, 0]) == 1 and int(p.named_target[0, 0, 1]) == 7
    assert int(p.urgent_time[0, 5]) < 0  # the other team hears nothing
    assert int(p.urgent_time[0, 1]) < 0  # nor does the sender
    s2, ev2 = step(s1, Commands.idle(1, 10))
    p2 = observe(p, s2, ev2)
    assert int(p2.urgent_time[0, 0]) == 1  # nothing new in turn 2
    assert table2_state(p2, s2, T)[0, 0] == index(requests=2, near=2)


def test_codes_round_trip():
    target = torch.tensor([-1, 3, -1, 9])
    attacker = torch.tensor([-1, -1, 4, 0])
    code = comms.encode(target, attacker)
    assert code[0] == -1
    t, a = comms.decode(code, 10)
    assert t.tolist() == target.tolist() and a.tolist() == attacker.tolist()
    # foreign codes (out of the id range) decode to nothing
    assert comms.decode(torch.tensor([2**40]), 10)[0].item() == -1


def test_a_hit_sets_the_last_damage_and_the_shooter():
    """Robot 5 shoots robot 0 point blank: BigDamage becomes 1 and 5 is the last shooter."""
    robots = spread_out()
    robots[5] = (100.0, 160.0, 180.0)  # just north of robot 0, gun pointing south
    s = two_teams(robots)
    s.gun_heat[:] = 0.0
    c = Commands.idle(1, 10)
    c.fire[0, 5], c.fire_power[0, 5] = True, 3.0
    s1, ev = step(s, c)
    p = Perception.empty(1, 10, torch.float64)
    for _ in range(5):
        p = observe(p, s1, ev)
        if ev.bullet_victim.ge(0).any():
            break
        s1, ev = step(s1, Commands.idle(1, 10))
    assert float(p.last_damage[0, 0]) == 16.0 and int(p.last_shooter[0, 0]) == 5
    assert table2_state(p, s1, T)[0, 0] == index(big=1, near=2)


def test_tracks_of_all_helper_is_consistent():
    s = two_teams(spread_out())
    p = knowing(s, tracks_of_all(s, 0))
    assert int(p.known[0, 0].sum()) == 9
