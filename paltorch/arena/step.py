"""One Robocode turn for B battles, as a recipe in the order of ``Battle.runTurn`` (spec §16).

Differences from Robocode 1.9.3.9 (everything else follows the spec to float64 precision):

- Robocode processes robots (step 3b) and bullets (step 2) one at a time in a random order; the
  batch resolves them together. This shows only where two objects interact in the same step:
  two moving robots that touch (each is tested against the others' boxes from the start of the
  robot phase), a bullet whose segment crosses two robots (the lower index is hit), two bullets
  that reach one robot that the first kills (the later ones, in slot order, fly on), the segment
  of a bullet not yet updated in the bullet-bullet test (here always this turn's), and the order
  in which several energy changes of one robot in one phase are rounded.
- Start positions ignore the boxes left by higher-index robots of the previous round (spec §13.1).
- No plain ``Robot`` / ``JuniorRobot`` (every robot takes wall damage), no sentry robots, no
  robot-side event queue, no skipped turns, only broadcast messages; halting robots in the round
  tail is the robot programs' business.
- Scan bearings and distances use torch's ``atan2``/``hypot`` rather than Java's fdlibm: they can
  differ from Robocode's by 1 ulp (spec §9.3).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import Tensor

from paltorch.arena.angles import normal_relative_angle
from paltorch.arena.commands import Commands
from paltorch.arena.constants import (
    DEATH_ACTIVITY_ENERGY,
    MAX_TURN_RATE_RADIANS,
    MAX_VELOCITY,
    PI,
    ROBOT_HIT_DAMAGE,
    STATE_ACTIVE,
    STATE_DEAD,
    STATE_HIT_ROBOT,
    STATE_HIT_WALL,
)
from paltorch.arena.events import TurnEvents
from paltorch.arena.geometry import box_corner
from paltorch.arena.rules import bullets as bullet_rules
from paltorch.arena.rules import collisions, movement, radar, teams
from paltorch.arena.rules import energy as energy_rules
from paltorch.arena.state import ArenaState

# A robot rammed by more than this many robots in one turn loses the rest in one subtraction.
_SEQUENTIAL_RAMS = 2


@dataclass(frozen=True)
class Geometry:
    """The geometric questions a turn asks, as swappable functions (the rules stay in ``step``).

    Each field has the signature and the tensor outputs of the torch function it defaults to;
    ``paltorch.arena.pymunk_backend.PymunkGeometry`` answers the same questions with pymunk.

    Attributes:
        bullets_hit_walls: ``rules.bullets.bullets_hit_walls`` (bullet point within 3 px of a wall).
        bullets_hit_robots: ``rules.bullets.bullets_hit_robots`` (segment against robot boxes).
        bullets_hit_bullets: ``rules.bullets.bullets_hit_bullets`` (segment against segment).
        wall_contacts: ``rules.collisions.wall_contacts`` (robot box past each of the four walls).
        boxes_overlap: ``rules.collisions.boxes_overlap`` (robot box against robot box, pairwise).
        scan: ``rules.radar.scan`` (the radar's Arc2D sector against boxes).
    """

    bullets_hit_walls: Callable = bullet_rules.bullets_hit_walls
    bullets_hit_robots: Callable = bullet_rules.bullets_hit_robots
    bullets_hit_bullets: Callable = bullet_rules.bullets_hit_bullets
    wall_contacts: Callable = collisions.wall_contacts
    boxes_overlap: Callable = collisions.boxes_overlap
    scan: Callable = radar.scan


TORCH_GEOMETRY = Geometry()  # the default: the batched torch ports of the java.awt.geom tests


def _sum(t: Tensor) -> Tensor:
    """``[B, N] -> [B]`` sum over robots."""
    return t.sum(-1)


def _per_slot(robot_values: Tensor, per_robot: int) -> Tensor:
    """``[B, N] -> [B, K]``: each robot's value in each of its bullet slots."""
    return robot_values.repeat_interleave(per_robot, dim=1)


def _scatter_robots(index: Tensor, values: Tensor, num_robots: int) -> Tensor:
    """``[B, K]`` values added into ``[B, N]`` at ``index`` (entries with index -1 are skipped)."""
    out = torch.zeros(index.shape[0], num_robots, dtype=values.dtype, device=values.device)
    return out.scatter_add_(1, index.clamp(min=0), torch.where(index >= 0, values, torch.zeros_like(values)))


def _gather(values: Tensor, index: Tensor) -> Tensor:
    """``values [B, N]`` at ``index [B, M]`` (index -1 reads robot 0; mask the result)."""
    return torch.gather(values, 1, index.clamp(min=0))


def _apply_setters(s: ArenaState, c: Commands, alive: Tensor) -> dict[str, Tensor]:
    """``loadCommands``: the robot's setters replace the engine's copy (spec §3.1).

    ``setAhead`` and body turns are ignored at energy 0 (BasicRobotProxy.setMoveImpl).
    """
    enabled = alive & (s.energy > 0)
    return {
        "distance": torch.where(c.set_distance & enabled, c.distance, s.distance_remaining),
        "body": torch.where(c.set_body_turn & enabled, c.body_turn, s.body_turn_remaining),
        "gun": torch.where(c.set_gun_turn & alive, c.gun_turn, s.gun_turn_remaining),
        "radar": torch.where(c.set_radar_turn & alive, c.radar_turn, s.radar_turn_remaining),
        "max_velocity": torch.where(
            c.set_max_velocity, torch.clamp(c.max_velocity.abs(), max=MAX_VELOCITY), s.max_velocity
        ),
        "max_turn_rate": torch.where(
            c.set_max_turn_rate, torch.clamp(c.max_turn_rate.abs(), max=MAX_TURN_RATE_RADIANS), s.max_turn_rate
        ),
        "adjust_gun": torch.where(c.set_adjust_gun_for_body, c.adjust_gun_for_body, s.adjust_gun_for_body),
        "adjust_radar_gun": torch.where(c.set_adjust_radar_for_gun, c.adjust_radar_for_gun, s.adjust_radar_for_gun),
        "adjust_radar_body": torch.where(c.set_adjust_radar_for_body, c.adjust_radar_for_body, s.adjust_radar_for_body),
    }


def _kill_effects(s: ArenaState, died: Tensor, alive: Tensor, energy: Tensor) -> tuple[Tensor, Tensor, Tensor]:
    """``RobotPeer.kill``: living teammates of a dead leader lose 30; each death is 10 of activity.

    Returns:
        energy, zeroed ``[B, N]`` (disabled by the penalty), activity loss ``[B]``.
    """
    penalty = teams.leader_death_damage(s.team, s.is_leader, died, alive, energy)
    raw = energy - penalty
    energy_after, zeroed = energy_rules.clamp_disabled(raw)
    loss = _sum(energy - raw) + DEATH_ACTIVITY_ENERGY * _sum(died.to(energy.dtype))
    return torch.where(penalty > 0, energy_after, energy), zeroed & (penalty > 0), loss


def step(
    state: ArenaState, commands: Commands, validate: bool = True, geometry: Geometry = TORCH_GEOMETRY
) -> tuple[ArenaState, TurnEvents]:
    """Advances every battle by one turn (spec §16) and reports what happened.

    Args:
        state: the arena after turn t-1.
        commands: ``[B, N]`` what the robots set at time t-1, executed in this turn t.
        validate: check the commands (a host sync); see ``Commands.validate``.
        geometry: who answers the geometric questions (default: the torch functions).

    Returns:
        The state after turn t and the turn's events.
    """
    if validate:
        commands.validate()
    s, c = state, commands
    b, n = s.x.shape
    per = s.bullets_per_robot
    width, height = s.width[:, None], s.height[:, None]  # [B, 1]
    alive0 = s.alive

    # 1. loadCommands: setters, then the shot (spec §3, §6.2)
    cmd = _apply_setters(s, c, alive0)
    distance, body_rem, gun_rem, radar_rem = cmd["distance"], cmd["body"], cmd["gun"], cmd["radar"]
    shoot = bullet_rules.can_fire(c.fire, s.gun_heat, s.energy, alive0)
    power = torch.where(shoot, bullet_rules.fire_power(c.fire_power, s.energy), 0.0)
    energy_raw = torch.where(shoot, s.energy - power, s.energy)
    activity = _sum(s.energy - energy_raw)
    energy, zeroed = energy_rules.clamp_disabled(energy_raw)
    zeroed = zeroed & shoot
    heat = torch.where(shoot, s.gun_heat + bullet_rules.gun_heat(power), s.gun_heat)
    new_slot, fired_slot, overflow = bullet_rules.place_bullets(s.bullet_active, shoot, per)
    b_active = s.bullet_active | new_slot
    b_x = torch.where(new_slot, _per_slot(s.x, per), s.bullet_x)
    b_y = torch.where(new_slot, _per_slot(s.y, per), s.bullet_y)
    b_heading = torch.where(new_slot, _per_slot(s.gun_heading, per), s.bullet_heading)
    b_power = torch.where(new_slot, _per_slot(power, per), s.bullet_power)
    owner = s.bullet_owner

    # 2. updateBullets: move, walls, robots (boxes of turn t-1), bullets (spec §6.4, §6.5)
    last_x, last_y = b_x, b_y
    b_x, b_y = bullet_rules.move_bullets(b_x, b_y, b_heading, b_power, b_active)
    missed = geometry.bullets_hit_walls(b_x, b_y, width, height, b_active)
    flying = b_active & ~missed
    victim = geometry.bullets_hit_robots(last_x, last_y, b_x, b_y, owner, flying, s.box_x, s.box_y, alive0)
    damage = torch.where(victim >= 0, bullet_rules.bullet_damage(b_power), 0.0)
    hits = bullet_rules.surviving_hits(victim, damage, energy)
    victim = torch.where(hits, victim, -1)
    damage = torch.where(hits, damage, 0.0)
    flying = flying & ~hits
    partner = geometry.bullets_hit_bullets(last_x, last_y, b_x, b_y, owner, flying)
    bonus = _scatter_robots(torch.where(hits, owner, -1), bullet_rules.bullet_hit_bonus(b_power), n)
    bonus = torch.where(alive0, bonus, 0.0)  # a dead shooter gains nothing (spec §6.5)
    taken = _scatter_robots(victim, damage, n)
    hit_count = _scatter_robots(victim, torch.ones_like(damage), n)
    energy = energy + bonus
    energy_raw = energy - taken
    activity = activity + _sum(energy - energy_raw)
    energy, z = energy_rules.clamp_disabled(energy_raw)
    zeroed = zeroed | (z & (hit_count > 0))
    # BulletHitEvent carries the victim's energy after the bullet phase (before the robots move and
    # ram); with two hits on one robot in one turn the real value depends on Robocode's order (spec §16)
    hit_energy = torch.where(hits, _gather(energy, victim), 0.0)
    died = alive0 & (hit_count > 0) & (energy_raw < energy_rules.DISABLED_ENERGY_THRESHOLD)
    alive = alive0 & ~died
    energy, z, loss = _kill_effects(s, died, alive, energy)
    zeroed, activity = zeroed | z, activity + loss
    inactivity_energy, reset = energy_rules.account_activity(s.inactivity_energy, activity)
    inactive_count = torch.where(reset, 0, s.inactive_turn_count)
    victim_box_x, victim_box_y = _gather(s.box_x, victim), _gather(s.box_y, victim)
    table_x, table_y = bullet_rules.hit_report_position(last_x, last_y, b_x, b_y, victim_box_x, victim_box_y)
    table_x = torch.where(hits, table_x, torch.where(partner >= 0, last_x, b_x))
    table_y = torch.where(hits, table_y, torch.where(partner >= 0, last_y, b_y))
    hit_bearing = bullet_rules.hit_by_bullet_bearing(b_heading, _gather(s.heading, victim))
    distance = torch.where(zeroed, 0.0, distance)
    body_rem = torch.where(zeroed, 0.0, body_rem)

    # 3a. zap decision (spec §11)
    zap_now = (inactive_count > s.inactivity_time)[:, None]  # [B, 1]

    # 3b. each robot: cool, turn body / gun / radar, move, walls, rams, zap (spec §4-§8, §11)
    heat = torch.where(alive, bullet_rules.cool_guns(heat, s.gun_cooling_rate[:, None]), heat)
    heading, gun_h, radar_h, body_rem, gun_rem, radar_rem = movement.turn_body(
        s.heading, s.gun_heading, s.radar_heading, body_rem, gun_rem, radar_rem,
        s.velocity, cmd["max_turn_rate"], cmd["adjust_gun"], cmd["adjust_radar_body"], s.in_collision | ~alive,
    )  # fmt: skip
    gun_h2, radar_h2, gun_rem2, radar_rem2 = movement.turn_gun(
        gun_h, radar_h, gun_rem, radar_rem, cmd["adjust_radar_gun"]
    )
    radar_h2, radar_rem2 = movement.turn_radar(radar_h2, radar_rem2)
    gun_h, gun_rem = torch.where(alive, gun_h2, s.gun_heading), torch.where(alive, gun_rem2, gun_rem)
    radar_h, radar_rem = torch.where(alive, radar_h2, s.radar_heading), torch.where(alive, radar_rem2, radar_rem)
    x, y, velocity, distance, over_driving, moved = movement.move(
        s.x, s.y, heading, s.velocity, distance, cmd["max_velocity"], s.over_driving, alive
    )
    x, y, wall_hit, wall_bearing, wall_damage = collisions.hit_walls(
        x, y, heading, velocity, width, height, alive, geometry.wall_contacts
    )
    velocity = torch.where(wall_hit, 0.0, velocity)
    distance = torch.where(wall_hit, 0.0, distance)
    refresh = moved | wall_hit
    box_x = torch.where(refresh, box_corner(x), s.box_x)
    box_y = torch.where(refresh, box_corner(y), s.box_y)
    energy_raw = energy - wall_damage
    energy_w, z = energy_rules.clamp_disabled(energy_raw)
    energy = torch.where(wall_hit, energy_w, energy)
    zeroed = z & wall_hit

    ram_victim, ram_angle, ram_bearing, at_fault = collisions.ram_robots(
        x, y, heading, velocity, box_x, box_y, s.box_x, s.box_y, alive, geometry.boxes_overlap
    )
    x = torch.where(at_fault, x - velocity * torch.sin(heading), x)  # undo the move; box stays (spec §1.4)
    y = torch.where(at_fault, y - velocity * torch.cos(heading), y)
    velocity = torch.where(at_fault, 0.0, velocity)
    distance = torch.where(at_fault, 0.0, distance)
    rammed = _scatter_robots(ram_victim, torch.ones_like(x), n)  # [B, N] times each robot was rammed
    energy_before_rams = energy
    energy = torch.where(at_fault, energy - ROBOT_HIT_DAMAGE, energy)
    for i in range(1, _SEQUENTIAL_RAMS + 1):  # one subtraction per ram, as Robocode rounds them
        energy = torch.where(rammed >= i, energy - ROBOT_HIT_DAMAGE, energy)
    energy = energy - torch.clamp(rammed - _SEQUENTIAL_RAMS, min=0) * ROBOT_HIT_DAMAGE
    activity = _sum(energy_before_rams - energy)
    energy_raw = energy
    energy, z = energy_rules.clamp_disabled(energy)
    zeroed = zeroed | (z & (at_fault | (rammed > 0)))
    ram_died = alive & (rammed > 0) & (energy_raw < energy_rules.DISABLED_ENERGY_THRESHOLD)
    ram_victim_bearing = normal_relative_angle(PI + ram_angle - _gather(heading, ram_victim))

    zapping = alive & ~ram_died & zap_now
    energy, zap_killed, z = energy_rules.zap(energy, zapping)
    zeroed = zeroed | z
    died_3b = ram_died | zap_killed
    alive_end = alive & ~died_3b
    energy, z, loss = _kill_effects(s, died_3b, alive_end, energy)
    zeroed = zeroed | z
    activity = activity + loss
    inactivity_energy, reset = energy_rules.account_activity(inactivity_energy, activity)
    inactive_count = torch.where(reset, 0, inactive_count) + 1  # 6. end of turn
    distance = torch.where(zeroed, 0.0, distance)
    body_rem = torch.where(zeroed, 0.0, body_rem)
    energy = torch.where(alive_end, energy, 0.0)

    # 3c. scans after all robots moved, then messages (spec §9, §12.2)
    changed = (x != s.x) | (y != s.y) | (heading != s.heading) | (gun_h != s.gun_heading) | (radar_h != s.radar_heading)
    scanning = alive_end & ~s.is_droid & (changed | c.scan)
    scanned, scan_bearing, scan_distance = geometry.scan(
        x, y, heading, s.radar_heading, radar_h, box_x, box_y, scanning, alive_end
    )
    message = teams.deliver_messages(c.message, alive_end)

    # 4-5. deaths and the end of the round (spec §10.3, §14)
    died_now = died | died_3b
    time = s.time + 1
    decided = ~s.round_over & (teams.teams_alive(s.team, alive_end) <= 1)
    winner = torch.where(decided, teams.surviving_team(s.team, alive_end), -1)
    robot_state = torch.where(
        ~alive_end,
        STATE_DEAD,
        torch.where(at_fault, STATE_HIT_ROBOT, torch.where(wall_hit, STATE_HIT_WALL, STATE_ACTIVE)),
    )
    b_active = flying & (partner < 0)

    new_state = s.replace(
        x=x, y=y, heading=heading, gun_heading=gun_h, radar_heading=radar_h, velocity=velocity,
        energy=energy, gun_heat=heat, box_x=box_x, box_y=box_y,
        distance_remaining=distance, body_turn_remaining=body_rem,
        gun_turn_remaining=gun_rem, radar_turn_remaining=radar_rem,
        max_velocity=cmd["max_velocity"], max_turn_rate=cmd["max_turn_rate"],
        adjust_gun_for_body=cmd["adjust_gun"], adjust_radar_for_gun=cmd["adjust_radar_gun"],
        adjust_radar_for_body=cmd["adjust_radar_body"],
        over_driving=over_driving, in_collision=at_fault, alive=alive_end, robot_state=robot_state,
        bullet_active=b_active, bullet_x=b_x, bullet_y=b_y, bullet_last_x=last_x, bullet_last_y=last_y,
        bullet_heading=b_heading, bullet_power=b_power,
        time=time, total_turns=s.total_turns + 1,
        inactive_turn_count=inactive_count, inactivity_energy=inactivity_energy,
        round_over=s.round_over | decided, decided_turn=torch.where(decided, time, s.decided_turn),
    )  # fmt: skip
    events = TurnEvents(
        fired=shoot & (fired_slot >= 0), fired_power=power, fired_slot=fired_slot, bullet_overflow=overflow,
        bullet_owner=owner, bullet_power=b_power, bullet_heading=b_heading,
        bullet_x=table_x, bullet_y=table_y, bullet_flew=s.bullet_active | new_slot,
        bullet_victim=victim, bullet_damage=damage, bullet_hit_x=b_x, bullet_hit_y=b_y, bullet_hit_energy=hit_energy,
        bullet_hit_bearing=torch.where(hits, hit_bearing, 0.0),
        bullet_missed=missed, bullet_hit_bullet=partner,
        wall_hit=wall_hit, wall_bearing=wall_bearing, wall_damage=wall_damage,
        ram_victim=ram_victim, ram_bearing=torch.where(at_fault, ram_bearing, 0.0),
        ram_victim_bearing=torch.where(at_fault, ram_victim_bearing, 0.0),
        scanned=scanned, scan_bearing=scan_bearing, scan_distance=scan_distance,
        message=message, died=died_now, disabled=alive_end & (energy == 0), zapped=zapping,
        round_decided=decided, winner_team=winner,
    )  # fmt: skip
    return new_state, events
