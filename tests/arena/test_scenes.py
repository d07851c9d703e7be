"""Small drawn scenes, one per collision kind (spec §6-§12)."""

from __future__ import annotations

import math

import torch

from paltorch.arena import Commands, step
from tests.arena.helpers import commands, run, scene


def test_bullet_hits_stationary_robot():
    """A (100,300) ->east, B at (400,300). A power-3 shot leaves at t=31 (gun heat 3.0 first);
    it flies 11 px/turn and reaches B's box edge (382) in turn 56: B 100 -> 84, A +9."""
    s = scene([(100, 300, 90), (400, 300, 0)])
    for _ in range(30):
        s, _ = step(s, Commands.idle(1, 2))
    s, events = run(s, commands(2, fire_power={0: 3.0}), 30)
    hit_turn = next(i for i, e in enumerate(events) if (e.bullet_victim >= 0).any()) + 31
    assert hit_turn == 56
    assert s.energy[0].tolist() == [100 - 3 + 9, 84]


def test_wall_hit_at_45_degrees_moves_back_along_heading():
    """Spec §7 [T:c t=122]: a robot at 135 deg hitting the east wall is moved back on its line."""
    s = scene([(770, 220, 135), (100, 100, 0)])
    s, events = run(s, commands(2, distance={0: math.inf}), 20)
    turn = next(i for i, e in enumerate(events) if e.wall_hit[0, 0])
    e = events[turn]
    assert float(e.wall_damage[0, 0]) >= 0
    assert float(s.x[0, 0]) == 782.0
    # moved back along the 135 deg line: x + y stays what the line gives
    assert abs(float(s.x[0, 0] - 770) + float(s.y[0, 0] - 220)) < 1e-9


def test_head_on_ram_both_at_fault():
    """Spec §8 [T:d t=11]: two robots driving at each other both ram; each loses 2 x 0.6."""
    s = scene([(300, 300, 90), (444, 300, 270)])
    s, events = run(s, commands(2, distance={0: 500, 1: 500}), 11)
    e = events[-1]
    assert e.ram_victim[0].tolist() == [1, 0]
    assert s.energy[0].tolist() == [100 - 0.6 - 0.6, 100 - 0.6 - 0.6]
    assert s.in_collision[0].tolist() == [True, True]


def test_crossing_bullets_collide_head_on_bullets_pass():
    """Spec §6.4 [T:k]: crossing segments collide, collinear ones never do."""
    s = scene([(200, 500, 90), (500, 250, 0), (200, 800, 90), (600, 800, 270)], width=1000, height=1000)
    for _ in range(30):
        s, _ = step(s, Commands.idle(1, 4))
    s, events = run(s, commands(4, fire_power={0: 1.0, 1: 2.0, 2: 1.0, 3: 3.0}), 40)
    owners_collided = set()
    for e in events:
        hb = e.bullet_hit_bullet[0]
        owners_collided |= {int(e.bullet_owner[0, k]) for k in (hb >= 0).nonzero().flatten()}
    assert owners_collided == {0, 1}


def test_scan_sees_box_inside_radius_not_centre():
    """Spec §9.2 [T:f]: a target whose centre is 1205 px away but box edge 1187 px is scanned."""
    s = scene([(1500, 1500, 270), (295, 1500, 0), (2369.74, 630.26, 0)], width=3000, height=3000)
    s, events = run(s, commands(3, radar_turn={0: math.radians(90)}), 2)
    seen = events[0].scanned[0, 0] | events[1].scanned[0, 0]
    assert seen.tolist() == [False, True, False]
    assert float(events[0].scan_distance[0, 0, 1] + events[1].scan_distance[0, 0, 1]) == 1205.0


def test_leader_death_penalty_and_droid_never_scans():
    """Spec §10.3, §12: the leader's death costs living teammates 30; Droids have no radar."""
    s = scene([(300, 300, 0), (100, 500, 180), (100, 300, 90)], teams=[0, 0, 2], leaders=[True, False, False],
              droids=[False, True, False])  # fmt: skip
    assert s.energy[0].tolist() == [200, 120, 100]
    s = s.replace(energy=torch.tensor([[0.5, 120, 100]], dtype=torch.float64))
    for _ in range(30):
        s, _ = step(s, commands(3, radar_turn={1: math.inf}))
    s, events = run(s, commands(3, fire_power={2: 1.0}), 20)
    assert not bool(torch.stack([e.scanned[0, 1] for e in events]).any())  # the droid never scans
    died_turn = next(i for i, e in enumerate(events) if e.died[0, 0])
    assert float(s.energy[0, 1]) == 90 and not bool(s.alive[0, 0]) and died_turn >= 0


def test_messages_arrive_next_turn_to_teammates_only():
    """Spec §12.2 [T:h]: sent at t (executed in turn t+1) -> in that turn's events, to teammates."""
    s = scene([(300, 300, 0), (100, 500, 0), (600, 300, 0)], teams=[0, 0, 2], leaders=[True, False, False])
    s, ev = step(s, commands(3, message={1: 7}))
    from paltorch.arena.rules.teams import inbox

    box = inbox(ev.message, s.team, s.alive)[0]
    assert box[0, 1] == 7 and box[2, 1] == -1 and box[1, 1] == -1
