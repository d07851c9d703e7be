"""One Robocode turn of one battle, scalar, as a recipe in the order of ``Battle.runTurn`` (spec §16).

Twin of ``paltorch.arena.step``: the same state (``ArenaArrays``, updated in place), the same
commands and the same events (``EventArrays``, every field written with the meaning documented in
``paltorch.arena.events``). Differences from the torch engine:

- Robots (step 3b) and bullets (step 2) are processed one at a time in index / slot order (Robocode:
  a random order), each completely, so the sequential rules of spec §6.4, §8 and §16 hold exactly:
  a robot is tested against the others' boxes as they are at that moment (already-moved robots with
  their new boxes and positions, a victim with its heading of that moment), a robot killed earlier in
  the turn no longer moves, rams nor is rammed, a bullet crossing two robots hits the first living one
  in index order, a robot killed by an earlier bullet is no target for later ones, the bullet-bullet
  test takes the other bullet's latest segment, a robot is zapped right after its own move (before
  later robots ram it), the leader-death penalty hits the teammates alive at that moment, and every
  energy change is rounded, clamped and counted as activity one at a time
  (``Battle.resetInactiveTurnCount`` per change).
- ``BulletHit`` energy (``bullet_hit_energy``) is the victim's energy right after that bullet.
- A shooter gains its hit bonus only while it lives (the torch engine: while it lived at the start of
  the turn); the energy of a dead robot is 0 either way.
- A bullet destroyed by a bullet that was updated before it (so it was not moved this turn) reports
  its reset position ``lastX`` from the turn before (``bullet_x``) and its position of the start of the
  turn (``bullet_hit_x``).
- Scan bearings and distances, and ram angles, use Java's fdlibm ``atan2`` / ``hypot``.
Everything else (no plain Robot / JuniorRobot, no sentries, no event queue, only broadcast
messages) is as in ``paltorch.arena.step``.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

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
from paltorch.arena.state import ArenaState
from paltorch.compiled import layout
from paltorch.compiled.arena.angles import normal_relative_angle
from paltorch.compiled.arena.geometry import box_corner
from paltorch.compiled.arena.jit import jit, jit_inline, jit_nogil, over_battles
from paltorch.compiled.arena.rules import bullets as bullet_rules
from paltorch.compiled.arena.rules import collisions, movement, radar, teams
from paltorch.compiled.arena.rules import energy as energy_rules

# Per-battle working memory of a turn, preallocated once (no allocation inside a turn).
StepScratch = namedtuple(
    "StepScratch",
    (
        "fresh",  # [B, K] bool: fired this turn and not yet updated (segment (0,0)-(0,0))
        "scanning",  # [B, N] bool: scans in step 3c (moved, turned or asked)
        "last_radar",  # [B, N] float: radar heading at the start of the turn
        "live",  # [B, K] int64: the slots active when step 2 starts, ascending (the first live_count[b])
        "live_count",  # [B] int64
    ),
    defaults=(None, None),  # a checkpoint from before these fields loads (CompiledBattles rebuilds the scratch)
)


def make_scratch(b: int, n: int, k: int) -> StepScratch:
    """``StepScratch`` for B battles of N robots and K bullet slots."""
    return StepScratch(
        np.zeros((b, k), dtype=np.bool_),
        np.zeros((b, n), dtype=np.bool_),
        np.zeros((b, n)),
        np.zeros((b, k), dtype=np.int64),
        np.zeros(b, dtype=np.int64),
    )


@jit
def _min_abs(value: float, limit: float) -> float:
    """``min(|value|, limit)`` as ``torch.clamp(value.abs(), max=limit)`` (NaN stays NaN)."""
    a = abs(value)
    return limit if a > limit else a


@jit_inline
def _apply_setters(b: int, st, cmd, i: int) -> None:
    """``loadCommands``: robot ``i``'s setters replace the engine's copy (spec §3.1).

    ``setAhead`` and body turns are ignored at energy 0 (BasicRobotProxy.setMoveImpl).
    """
    alive = st.alive[b, i]
    enabled = alive and st.energy[b, i] > 0
    if cmd.set_distance[b, i] and enabled:
        st.distance_remaining[b, i] = cmd.distance[b, i]
    if cmd.set_body_turn[b, i] and enabled:
        st.body_turn_remaining[b, i] = cmd.body_turn[b, i]
    if cmd.set_gun_turn[b, i] and alive:
        st.gun_turn_remaining[b, i] = cmd.gun_turn[b, i]
    if cmd.set_radar_turn[b, i] and alive:
        st.radar_turn_remaining[b, i] = cmd.radar_turn[b, i]
    if cmd.set_max_velocity[b, i]:
        st.max_velocity[b, i] = _min_abs(cmd.max_velocity[b, i], MAX_VELOCITY)
    if cmd.set_max_turn_rate[b, i]:
        st.max_turn_rate[b, i] = _min_abs(cmd.max_turn_rate[b, i], MAX_TURN_RATE_RADIANS)
    if cmd.set_adjust_gun_for_body[b, i]:
        st.adjust_gun_for_body[b, i] = cmd.adjust_gun_for_body[b, i]
    if cmd.set_adjust_radar_for_gun[b, i]:
        st.adjust_radar_for_gun[b, i] = cmd.adjust_radar_for_gun[b, i]
    if cmd.set_adjust_radar_for_body[b, i]:
        st.adjust_radar_for_body[b, i] = cmd.adjust_radar_for_body[b, i]


@jit_inline
def _count_activity(b: int, st, loss: float) -> None:
    """``Battle.resetInactiveTurnCount(loss)`` of battle ``b``."""
    remainder, reset = energy_rules.account_activity(st.inactivity_energy[b], loss)
    st.inactivity_energy[b] = remainder
    if reset:
        st.inactive_turn_count[b] = 0


@jit_inline
def _set_energy(b: int, st, i: int, new_energy: float, count: bool) -> None:
    """``RobotPeer.setEnergy(newEnergy, resetInactiveTurnCount)``: the loss counts as activity if
    ``count``; below 0.01 the energy is 0 and the remaining distance and body turn are zeroed."""
    old = st.energy[b, i]
    if count and old != new_energy:
        _count_activity(b, st, old - new_energy)
    energy, zeroed = energy_rules.clamp_disabled(new_energy)
    st.energy[b, i] = energy
    if zeroed:
        st.distance_remaining[b, i] = 0.0
        st.body_turn_remaining[b, i] = 0.0


@jit_inline
def _kill(b: int, st, ev, i: int) -> None:
    """``RobotPeer.kill``: 10 of activity; living teammates of a dead leader lose 30 (spec §10.3)."""
    _count_activity(b, st, DEATH_ACTIVITY_ENERGY)
    if not st.alive[b, i]:
        return
    ev.died[b, i] = True
    for m in range(st.x.shape[1]):
        damage = teams.leader_death_damage(b, st, i, m)
        if damage > 0:
            _set_energy(b, st, m, st.energy[b, m] - damage, True)
    _set_energy(b, st, i, st.energy[b, i] - st.energy[b, i], True)  # updateEnergy(-energy)
    st.alive[b, i] = False


@jit_inline
def _reset_events(b: int, ev) -> None:
    """Every field of ``ev[b]`` to its "nothing happened" value (-1, 0, False)."""
    n = ev.fired.shape[1]
    k = ev.bullet_owner.shape[1]
    for i in range(n):
        ev.fired[b, i] = False
        ev.fired_power[b, i] = 0.0
        ev.fired_slot[b, i] = -1
        ev.bullet_overflow[b, i] = False
        ev.wall_hit[b, i] = False
        ev.wall_bearing[b, i] = 0.0
        ev.wall_damage[b, i] = 0.0
        ev.ram_victim[b, i] = -1
        ev.ram_bearing[b, i] = 0.0
        ev.ram_victim_bearing[b, i] = 0.0
        ev.message[b, i] = -1
        ev.died[b, i] = False
        ev.disabled[b, i] = False
        ev.zapped[b, i] = False
        for j in range(n):
            ev.scanned[b, i, j] = False
            ev.scan_bearing[b, i, j] = 0.0
            ev.scan_distance[b, i, j] = 0.0
    for s in range(k):
        ev.bullet_victim[b, s] = -1
        ev.bullet_damage[b, s] = 0.0
        ev.bullet_hit_energy[b, s] = 0.0
        ev.bullet_hit_bearing[b, s] = 0.0
        ev.bullet_missed[b, s] = False
        ev.bullet_hit_bullet[b, s] = -1
    ev.round_decided[b] = False
    ev.winner_team[b] = -1


@jit_inline
def load_commands(b: int, st, cmd, ev, scratch) -> None:
    """Step 1, ``loadCommands``: setters, then the shot of every robot in index order (spec §3, §6.2)."""
    per = st.bullet_active.shape[1] // st.x.shape[1]
    for s in range(st.bullet_active.shape[1]):
        scratch.fresh[b, s] = False
    for i in range(st.x.shape[1]):
        _apply_setters(b, st, cmd, i)
        energy = st.energy[b, i]
        if not bullet_rules.can_fire(cmd.fire[b, i], st.gun_heat[b, i], energy, st.alive[b, i]):
            continue
        power = bullet_rules.fire_power(cmd.fire_power[b, i], energy)
        _set_energy(b, st, i, energy - power, True)
        st.gun_heat[b, i] = st.gun_heat[b, i] + bullet_rules.gun_heat(power)
        slot = bullet_rules.place_bullets(b, st.bullet_active, i, per)
        ev.fired_power[b, i] = power
        ev.fired_slot[b, i] = slot
        if slot < 0:
            ev.bullet_overflow[b, i] = True
            continue
        ev.fired[b, i] = True
        st.bullet_active[b, slot] = True
        st.bullet_x[b, slot] = st.x[b, i]
        st.bullet_y[b, slot] = st.y[b, i]
        st.bullet_heading[b, slot] = st.gun_heading[b, i]
        st.bullet_power[b, slot] = power
        scratch.fresh[b, slot] = True


@jit_inline
def _update_bullet(b: int, st, ev, scratch, k: int) -> None:
    """``BulletPeer.update`` of the active bullet ``k``: move, walls, robots, bullets (spec §6.4, §6.5)."""
    last_x, last_y = st.bullet_x[b, k], st.bullet_y[b, k]
    heading, power = st.bullet_heading[b, k], st.bullet_power[b, k]
    x, y = bullet_rules.move_bullets(last_x, last_y, heading, power)
    st.bullet_last_x[b, k], st.bullet_last_y[b, k] = last_x, last_y
    st.bullet_x[b, k], st.bullet_y[b, k] = x, y
    scratch.fresh[b, k] = False
    ev.bullet_x[b, k], ev.bullet_y[b, k] = x, y
    ev.bullet_hit_x[b, k], ev.bullet_hit_y[b, k] = x, y
    if bullet_rules.bullets_hit_walls(x, y, st.width[b], st.height[b]):
        ev.bullet_missed[b, k] = True
        st.bullet_active[b, k] = False
        return
    victim = bullet_rules.bullets_hit_robots(b, st, k)
    if victim >= 0:
        damage = bullet_rules.bullet_damage(power)
        _set_energy(b, st, victim, st.energy[b, victim] - damage, True)
        if st.energy[b, victim] <= 0 and st.alive[b, victim]:
            _kill(b, st, ev, victim)
        owner = st.bullet_owner[b, k]
        if st.alive[b, owner]:  # a dead shooter gains nothing (spec §6.5)
            _set_energy(b, st, owner, st.energy[b, owner] + bullet_rules.bullet_hit_bonus(power), True)
        ev.bullet_victim[b, k] = victim
        ev.bullet_damage[b, k] = damage
        ev.bullet_hit_energy[b, k] = st.energy[b, victim]
        ev.bullet_hit_bearing[b, k] = bullet_rules.hit_by_bullet_bearing(heading, st.heading[b, victim])
        ev.bullet_x[b, k], ev.bullet_y[b, k] = bullet_rules.hit_report_position(
            last_x, last_y, x, y, st.box_x[b, victim], st.box_y[b, victim]
        )
        st.bullet_active[b, k] = False
        return
    other = bullet_rules.bullets_hit_bullets(b, st, k, scratch.fresh, scratch.live, scratch.live_count[b])
    if other >= 0:  # both are reset to their own last position (their lastX: this turn's if updated)
        ev.bullet_hit_bullet[b, k] = other
        ev.bullet_hit_bullet[b, other] = k
        ev.bullet_x[b, k], ev.bullet_y[b, k] = last_x, last_y
        ev.bullet_x[b, other], ev.bullet_y[b, other] = st.bullet_last_x[b, other], st.bullet_last_y[b, other]
        if other > k:  # not updated this turn: it did not move
            st.bullet_last_x[b, other], st.bullet_last_y[b, other] = st.bullet_x[b, other], st.bullet_y[b, other]
        st.bullet_active[b, k] = False
        st.bullet_active[b, other] = False


@jit_inline
def update_bullets(b: int, st, ev, scratch) -> None:
    """Step 2, ``updateBullets``: every bullet in slot order, including the ones fired in step 1.

    The active slots are listed first (``scratch.live``, ascending): no slot becomes active during
    step 2, so the updates and the bullet-bullet test visit exactly the slots the full scans would
    pass, in the same order, in O(active) instead of O(K).
    """
    live = 0
    for k in range(st.bullet_active.shape[1]):
        active = st.bullet_active[b, k]
        if active:
            scratch.live[b, live] = k
            live += 1
        ev.bullet_flew[b, k] = active
        ev.bullet_owner[b, k] = st.bullet_owner[b, k]
        ev.bullet_power[b, k] = st.bullet_power[b, k]
        ev.bullet_heading[b, k] = st.bullet_heading[b, k]
        ev.bullet_x[b, k], ev.bullet_y[b, k] = st.bullet_x[b, k], st.bullet_y[b, k]
        ev.bullet_hit_x[b, k], ev.bullet_hit_y[b, k] = st.bullet_x[b, k], st.bullet_y[b, k]
        if not active:  # a slot that does not move: its segment is the point
            st.bullet_last_x[b, k], st.bullet_last_y[b, k] = st.bullet_x[b, k], st.bullet_y[b, k]
    scratch.live_count[b] = live
    for idx in range(live):
        k = scratch.live[b, idx]
        if st.bullet_active[b, k]:  # not destroyed by an earlier bullet of this turn
            _update_bullet(b, st, ev, scratch, k)


@jit_inline
def perform_move(b: int, st, cmd, ev, scratch, i: int, zap_now: bool) -> None:
    """Step 3b for robot ``i`` (``RobotPeer.performMove``): cool, turn body / gun / radar, move,
    walls, rams against the others as they are now, the scan decision, the zap (spec §4-§8, §11)."""
    if not st.alive[b, i]:
        st.in_collision[b, i] = False
        return
    st.gun_heat[b, i] = bullet_rules.cool_guns(st.gun_heat[b, i], st.gun_cooling_rate[b])
    x0, y0 = st.x[b, i], st.y[b, i]
    h0, g0, r0 = st.heading[b, i], st.gun_heading[b, i], st.radar_heading[b, i]
    scratch.last_radar[b, i] = r0
    heading, gun_h, radar_h, body_rem, gun_rem, radar_rem = movement.turn_body(
        h0, g0, r0, st.body_turn_remaining[b, i], st.gun_turn_remaining[b, i], st.radar_turn_remaining[b, i],
        st.velocity[b, i], st.max_turn_rate[b, i], st.adjust_gun_for_body[b, i], st.adjust_radar_for_body[b, i],
        st.in_collision[b, i],
    )  # fmt: skip
    gun_h, radar_h, gun_rem, radar_rem = movement.turn_gun(
        gun_h, radar_h, gun_rem, radar_rem, st.adjust_radar_for_gun[b, i]
    )
    radar_h, radar_rem = movement.turn_radar(radar_h, radar_rem)
    x, y, velocity, distance, over_driving, moved = movement.move(
        x0, y0, heading, st.velocity[b, i], st.distance_remaining[b, i], st.max_velocity[b, i], st.over_driving[b, i]
    )
    x, y, wall_hit, wall_bearing, wall_damage = collisions.hit_walls(x, y, heading, velocity, st.width[b], st.height[b])
    if wall_hit:
        velocity = 0.0
        distance = 0.0
    st.x[b, i], st.y[b, i], st.heading[b, i] = x, y, heading
    st.gun_heading[b, i], st.radar_heading[b, i] = gun_h, radar_h
    st.velocity[b, i], st.distance_remaining[b, i], st.over_driving[b, i] = velocity, distance, over_driving
    st.body_turn_remaining[b, i], st.gun_turn_remaining[b, i], st.radar_turn_remaining[b, i] = (
        body_rem, gun_rem, radar_rem,
    )  # fmt: skip
    if moved or wall_hit:
        st.box_x[b, i], st.box_y[b, i] = box_corner(x), box_corner(y)
    if wall_hit:
        ev.wall_hit[b, i], ev.wall_bearing[b, i], ev.wall_damage[b, i] = True, wall_bearing, wall_damage
        _set_energy(b, st, i, st.energy[b, i] - wall_damage, False)  # not activity (spec §11)

    victim, angle, bearing = collisions.ram_robots(b, st, i)
    st.in_collision[b, i] = victim >= 0
    if victim >= 0:  # undo the move; the box stays (spec §1.4)
        st.x[b, i] = x - velocity * math.sin(heading)
        st.y[b, i] = y - velocity * math.cos(heading)
        st.velocity[b, i] = 0.0
        st.distance_remaining[b, i] = 0.0
        _set_energy(b, st, i, st.energy[b, i] - ROBOT_HIT_DAMAGE, True)
        _set_energy(b, st, victim, st.energy[b, victim] - ROBOT_HIT_DAMAGE, True)
        if st.energy[b, victim] == 0 and st.alive[b, victim]:
            _kill(b, st, ev, victim)
        ev.ram_victim[b, i] = victim
        ev.ram_bearing[b, i] = bearing
        ev.ram_victim_bearing[b, i] = normal_relative_angle(PI + angle - st.heading[b, victim])

    changed = st.x[b, i] != x0 or st.y[b, i] != y0 or heading != h0 or gun_h != g0 or radar_h != r0
    scratch.scanning[b, i] = changed or cmd.scan[b, i]

    if zap_now:
        ev.zapped[b, i] = True
        energy, killed, zeroed = energy_rules.zap(st.energy[b, i])
        if killed:
            _kill(b, st, ev, i)
        else:
            st.energy[b, i] = energy
            if zeroed:
                st.distance_remaining[b, i] = 0.0
                st.body_turn_remaining[b, i] = 0.0


@jit_inline
def perform_scans(b: int, st, cmd, ev, scratch) -> None:
    """Step 3c: each living robot scans (not Droids), then dispatches its message (spec §9, §12.2)."""
    for i in range(st.x.shape[1]):
        alive = st.alive[b, i]
        if alive and scratch.scanning[b, i] and not st.is_droid[b, i]:
            radar.scan(b, st, ev, i, scratch.last_radar[b, i])
        ev.message[b, i] = teams.deliver_messages(cmd.message[b, i], alive)


@jit_inline
def step_battle(b: int, st, cmd, ev, scratch) -> None:
    """Advances battle ``b`` by one turn (spec §16), in place, and writes its events ``ev[b]``.

    Args:
        b: the battle.
        st: ``ArenaArrays`` after turn t-1, updated to after turn t.
        cmd: ``CommandArrays``, what the robots set at time t-1.
        ev: ``EventArrays``, the events of turn t (every field of battle b is written).
        scratch: ``make_scratch(B, N, K)``.
    """
    n = st.x.shape[1]
    _reset_events(b, ev)
    for i in range(n):
        scratch.scanning[b, i] = False
    # 1. loadCommands: setters, then the shot (spec §3, §6.2)
    load_commands(b, st, cmd, ev, scratch)
    # 2. updateBullets: move, walls, robots (boxes of turn t-1), bullets (spec §6.4, §6.5)
    update_bullets(b, st, ev, scratch)
    # 3a. zap decision (spec §11)
    zap_now = st.inactive_turn_count[b] > st.inactivity_time[b]
    # 3b. each robot in index order, completely (spec §4-§8, §11)
    for i in range(n):
        perform_move(b, st, cmd, ev, scratch, i, zap_now)
    # 3c. scans after all robots moved, then messages (spec §9, §12.2)
    perform_scans(b, st, cmd, ev, scratch)
    # 4-5. deaths and the end of the round (spec §10.3, §14)
    time = st.time[b] + 1
    decided = (not st.round_over[b]) and teams.teams_alive(b, st) <= 1
    ev.round_decided[b] = decided
    ev.winner_team[b] = teams.surviving_team(b, st) if decided else -1
    for i in range(n):
        alive = st.alive[b, i]
        if not alive:
            st.energy[b, i] = 0.0
            st.robot_state[b, i] = STATE_DEAD
        elif st.in_collision[b, i]:
            st.robot_state[b, i] = STATE_HIT_ROBOT
        elif ev.wall_hit[b, i]:
            st.robot_state[b, i] = STATE_HIT_WALL
        else:
            st.robot_state[b, i] = STATE_ACTIVE
        ev.disabled[b, i] = alive and st.energy[b, i] == 0
    st.time[b] = time
    st.total_turns[b] += 1
    if decided:
        st.round_over[b] = True
        st.decided_turn[b] = time
    # 6. inactiveTurnCount += 1
    st.inactive_turn_count[b] += 1


@jit_nogil
def _step_range(st, cmd, ev, scratch, lo: int, hi: int) -> None:
    """``step_battle`` of battles ``lo .. hi - 1``."""
    for b in range(lo, hi):
        step_battle(b, st, cmd, ev, scratch)


def step_battles(st, cmd, ev, scratch) -> None:
    """``step_battle`` of every battle, in parallel over battles (``numba.get_num_threads()`` threads)."""
    over_battles(_step_range, st.x.shape[0], st, cmd, ev, scratch)


def step_state(state: ArenaState, commands: Commands) -> tuple[ArenaState, TurnEvents]:
    """``paltorch.arena.step.step`` run by the compiled kernel (for tests and conformance).

    The state and commands are copied (floats as float64); the results are torch views of the
    kernel's numpy arrays.
    """
    st = layout.arena_arrays(state)
    cmd = layout.command_arrays(commands)
    b, n = st.x.shape
    k = st.bullet_active.shape[1]
    ev = layout.empty_events(b, n, k)
    step_battles(st, cmd, ev, make_scratch(b, n, k))
    return layout.tensors_of(st, ArenaState), layout.tensors_of(ev, TurnEvents)
