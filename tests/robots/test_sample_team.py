"""The MyFirstTeam port: the leader's loop, radar and broadcasts, the droids' aim-then-fire, and
Robocode's robot-side event rules (latency, the 2-turn event age, blocking calls)."""

from __future__ import annotations

import math

import pytest
import torch

from paltorch.arena import Commands, step
from paltorch.arena.constants import RADAR_TURN_RATE_RADIANS
from paltorch.robots.lineup import Lineup
from paltorch.robots.sample_team import RADAR_SPIN, SampleTeamPrograms, fresh
from tests.arena.helpers import scene

DROIDS = [False] * 5 + [False, True, True, True, True]


def sample_scene(robots):
    lineup = Lineup.build((["pal"], ["sample_team"]), 5, "cpu")
    s = scene(robots, teams=lineup.team[0].tolist(), leaders=lineup.is_leader[0].tolist(), droids=DROIDS)
    team = SampleTeamPrograms(1, 10, torch.float64, "cpu")
    team.start_round(torch.ones(1, dtype=torch.bool), s)
    return s, team, lineup


def play(s, team, lineup, turns, pal=None):
    """Steps with the sample team's commands for team 1 and idle (or ``pal``) ones for team 0."""
    log = []
    for _ in range(turns):
        c = lineup.merge(team.commands(s), pal if pal is not None else Commands.idle(1, 10))
        s, ev = step(s, c)
        team.after_turn(s, ev)
        log.append((s, ev, c))
    return s, log


FAR = [(60.0 + 60 * i, 60.0, 0.0) for i in range(5)]  # team 0 in a row at the bottom


def test_event_age_rule():
    """At robot time t only events of time t and t-1 are still queued (EventQueue.clear(t - 2))."""
    now = torch.tensor([10])
    assert fresh(torch.tensor([10, 9, 8]), now).tolist() == [True, True, False]


def test_leader_loop_ahead_back_with_a_spinning_radar():
    robots = FAR + [
        (400.0, 300.0, 90.0),
        (700.0, 500.0, 0.0),
        (100.0, 500.0, 0.0),
        (700.0, 300.0, 0.0),
        (300.0, 500.0, 0.0),
    ]
    s, team, lineup = sample_scene(robots)
    first = team.commands(s)
    assert bool(first.set_distance[0, 5]) and float(first.distance[0, 5]) == 100.0
    assert float(first.radar_turn[0, 5]) == pytest.approx(RADAR_SPIN) and not first.set_distance[0, 6]
    s, log = play(s, team, lineup, 60)
    xs = [float(st.x[0, 5]) for st, _, _ in log]
    assert max(xs) == pytest.approx(500.0)  # ahead(100) east, then back(100)
    back_home = [t for t, x in enumerate(xs) if x == pytest.approx(400.0) and t > 5]
    assert back_home, "back(100) returns to the start"
    radar = [float(st.radar_heading[0, 5]) for st, _, _ in log[:4]]
    steps = [(b - a) % (2 * math.pi) for a, b in zip(radar, radar[1:], strict=False)]
    assert steps == pytest.approx([RADAR_TURN_RATE_RADIANS] * 3)
    assert all(float(st.x[0, 6]) == 700.0 for st, _, _ in log)  # droids never move


def test_broadcast_then_droid_turns_then_fires():
    """The leader scans enemy 2 in turn t and sends at t; the droid gets it at t+1, turns its gun
    toward the reported position (20 deg/turn), and fire(3) follows the turn that ends the aim."""
    robots = FAR + [
        (400.0, 300.0, 180.0),
        (400.0, 500.0, 0.0),
        (100.0, 550.0, 0.0),
        (750.0, 550.0, 0.0),
        (750.0, 300.0, 0.0),
    ]
    s, team, lineup = sample_scene(robots)
    s.gun_heat[:] = 0.0
    s, log = play(s, team, lineup, 40)
    sent = [t for t, (_, ev, _) in enumerate(log, start=1) if int(ev.message[0, 5]) >= 0]
    assert sent, "the leader broadcast enemy positions"
    t_recv = sent[0]  # message of robot time t_recv - 1 delivered in turn t_recv
    droid_gun = [float(st.gun_heading[0, 6]) for st, _, _ in log]
    # the gun starts moving in the turn after the receipt (commands set at t_recv run in turn t_recv + 1)
    assert droid_gun[t_recv - 1] == droid_gun[0]
    assert droid_gun[t_recv] != droid_gun[0]
    fired = [t for t, (_, ev, _) in enumerate(log, start=1) if ev.fired[0, 6]]
    assert fired, "the droid fired"
    # the shot leaves with the gun at rest on its aim
    t_fire = fired[0]
    assert droid_gun[t_fire - 1] == droid_gun[t_fire - 2]


def test_no_broadcasts_while_the_leader_turns_after_a_hit():
    """A hit makes the leader turnLeft(90 - bearing); until the turn ends it sends nothing."""
    robots = (
        [(400.0, 100.0, 0.0)]
        + FAR[1:]
        + [(400.0, 300.0, 0.0), (700.0, 500.0, 0.0), (100.0, 500.0, 0.0), (750.0, 550.0, 0.0), (300.0, 550.0, 0.0)]
    )
    s, team, lineup = sample_scene(robots)
    s.gun_heat[0, 0] = 0.0
    pal = Commands.idle(1, 10)
    pal.fire[0, 0], pal.fire_power[0, 0] = True, 3.0  # robot 0 fires north at the leader (robot 5)
    s, ev = step(s, lineup.merge(team.commands(s), pal))
    team.after_turn(s, ev)
    s, log = play(s, team, lineup, 60)
    h = next(i for i, (_, ev, _) in enumerate(log) if ev.bullet_victim.eq(5).any())  # log index of the hit
    body = [float(st.heading[0, 5]) for st, _, _ in log]
    assert body[h] == body[h - 1] and body[h + 1] != body[h], "the turn starts in the turn after the hit"
    end = next(i for i in range(h + 1, len(log)) if float(log[i][0].body_turn_remaining[0, 5]) == 0.0)
    assert end > h + 2
    for i in range(h + 1, end + 1):  # commands set while the handler runs carry no message
        assert int(log[i][2].message[0, 5]) < 0


def test_with_robocode_names_the_leader_reports_its_own_droids():
    """PAL listed first: MyFirstLeader's isTeammate accepts none of its droids (names.py), so it
    broadcasts their positions too; with the true teams it does not."""
    robots = FAR + [
        (400.0, 300.0, 0.0),
        (400.0, 420.0, 0.0),
        (520.0, 300.0, 0.0),
        (400.0, 180.0, 0.0),
        (280.0, 300.0, 0.0),
    ]
    sent = {}
    for names in (True, False):
        lineup = Lineup.build((["pal"], ["sample_team"]), 5, "cpu", robocode_names=names)
        s = scene(robots, teams=lineup.team[0].tolist(), leaders=lineup.is_leader[0].tolist(), droids=DROIDS)
        team = SampleTeamPrograms(1, 10, torch.float64, "cpu", lineup.believed_mate)
        team.start_round(torch.ones(1, dtype=torch.bool), s)
        _, log = play(s, team, lineup, 12)
        codes = [int(c.message[0, 5]) for _, _, c in log]
        bits = 0
        for code in codes:
            bits |= max(code, 0)
        sent[names] = {j for j in range(10) if bits & ((1 << j) | (1 << (j + 31)))}
    assert sent[True] & {6, 7, 8, 9}, "its own droids are reported"
    assert not sent[False] & {6, 7, 8, 9}
    assert sent[True] & {0, 1, 2, 3, 4} and sent[False] & {0, 1, 2, 3, 4}


def test_commands_are_in_the_battle_dtype():
    """Every float command of MyFirstTeam is in the env's float dtype (none falls back to float32)."""
    from dataclasses import fields

    from paltorch.envs import BattleEnv

    env = BattleEnv(num_battles=3, opponent="static", seed=1, backend="torch")
    td = env.reset()
    for _ in range(120):  # the leader's ahead / back loop has turned at least once
        td = env.rand_step(td)["next"]
    floats = {f.name: getattr(env.sample.next, f.name).dtype for f in fields(Commands)}
    floats = {k: v for k, v in floats.items() if v.is_floating_point}
    assert floats and set(floats.values()) == {torch.float64}, floats
