"""The PAL robot programs of one battle: commands, perception, completions and Eq. 2 rewards.

Scalar twin of ``paltorch.robots.programs.PalPrograms``: the same three methods (plus
``start_round`` and ``observation``) for one battle ``b``, robot by robot, on the ``layout``
arrays (per-role state role-first ``[3, B, N]`` in ``ROLES`` order). The env's kernel calls them
for every battle of a batch; nothing here loops over battles.

What differs from the torch programs, and why:

- ``commands`` writes a command value only where its ``set_*`` flag is set (elsewhere the value
  of ``Commands.idle``, 0): torch computes ``body_turn`` / ``distance`` / ``gun_turn`` /
  ``radar_turn`` for every robot and leaves them where the flag is False, where the engine
  ignores them. The driver's PROGRAM-stream numbers are drawn only for the starting drivers.
- Messages of scripted robots are read as ``NO_MESSAGE`` from ``scripted`` (``Lineup.pal_view``).
- ``sin`` / ``cos`` / ``atan2`` / ``hypot`` are not torch's kernels (see ``perception``), so a
  float can differ from torch's in the last bit.
- Only the entry points (``start_round``, ``commands``, ``after_turn``, ``observation``) take
  the layout's namedtuples; the rules they call take the
  arrays they read (numba's compile time: see ``compiled.robots.perception``).
- Actions must be valid ids (``NUM_ACTIONS`` per role, as the env's specs say); they are not
  checked here (the torch code raises for a commander action out of range).
"""

from __future__ import annotations

from paltorch.compiled.arena import rng
from paltorch.compiled.arena.jit import jit
from paltorch.compiled.robots import comms, hits
from paltorch.compiled.robots import perception as perception_rules
from paltorch.compiled.robots.roles import commander, driver, gunner
from paltorch.robots.perception import NEVER
from paltorch.robots.programs import _DRIVER_LANES, HIT_REWARD_SCALE, ROLES

COMMANDER, DRIVER, GUNNER = ROLES.index("commander"), ROLES.index("driver"), ROLES.index("gunner")
NUM_ROLES = len(ROLES)


@jit
def start_round(b: int, pal, per) -> None:
    """``PalPrograms.start_round`` for battle b: fresh programs and perception (spec §13.4)."""
    n = pal.target.shape[1]
    for r in range(NUM_ROLES):
        for i in range(n):
            pal.action[r, b, i] = 0
            pal.active[r, b, i] = False
            pal.elapsed[r, b, i] = 0
            pal.energy_begin[r, b, i] = 0.0
            pal.hits[r, b, i] = 0
    for i in range(n):
        pal.target[b, i] = -1
        pal.lock[b, i] = False
        pal.driver_idle[b, i] = False
        pal.gun_fired[b, i] = False
        pal.gun_slot[b, i] = -1
        pal.gun_has_aim[b, i] = False
        pal.help_attacker[b, i] = -1
    for i in range(n):  # Perception.empty: nothing known, no hit, no message
        for j in range(n):
            per.known[b, i, j] = False
            per.x[b, i, j] = 0.0
            per.y[b, i, j] = 0.0
            per.heading[b, i, j] = 0.0
            per.velocity[b, i, j] = 0.0
            per.energy[b, i, j] = 0.0
            per.seen_time[b, i, j] = NEVER
            per.named_target[b, i, j] = -1
            per.named_time[b, i, j] = NEVER
        per.last_damage[b, i] = 0.0
        per.last_shooter[b, i] = -1
        per.urgent_time[b, i] = NEVER
        per.urgent_attacker[b, i] = -1
        per.normal_time[b, i] = NEVER


@jit
def commands(b: int, st, pal, per, tac, actions, choosing, cmd, scripted, full: bool) -> None:
    """``PalPrograms.commands`` for battle b: starts the chosen actions and writes every robot's commands.

    Args:
        st: ``ArenaArrays``, the arena after the last turn. pal: ``PalArrays``, in place.
        per: ``PerceptionArrays`` (read). tac: ``TacticsValues``.
        actions: ``[3, B, N]`` int64 actions, read where ``choosing [3, B, N]`` (bool) is True.
        cmd: ``CommandArrays``; every field of row ``b`` is written (without ``full``, only the rows
            of robots not ``scripted [B, N]``).
        full: also the PAL commands of scripted robots, as the torch programs compute them (the env
            replaces them with the sample team's; the fused loop skips them).
    """
    n = st.x.shape[1]
    for r in range(NUM_ROLES):
        for i in range(n):
            if choosing[r, b, i] and st.alive[b, i]:
                pal.action[r, b, i] = actions[r, b, i]
                pal.active[r, b, i] = True
                pal.elapsed[r, b, i] = 0
                pal.energy_begin[r, b, i] = st.energy[b, i]
                pal.hits[r, b, i] = 0
    key = -1  # the PROGRAM stream's key of this turn, hashed at the first starting driver
    for i in range(n):
        if scripted[b, i] and not full:
            continue
        alive = st.alive[b, i]
        # Commands.idle: nothing set, no message
        cmd.distance[b, i] = 0.0
        cmd.set_distance[b, i] = False
        cmd.body_turn[b, i] = 0.0
        cmd.set_body_turn[b, i] = False
        cmd.gun_turn[b, i] = 0.0
        cmd.set_gun_turn[b, i] = False
        cmd.radar_turn[b, i] = 0.0
        cmd.max_velocity[b, i] = 0.0
        cmd.set_max_velocity[b, i] = False
        cmd.max_turn_rate[b, i] = 0.0
        cmd.set_max_turn_rate[b, i] = False
        cmd.fire[b, i] = False
        cmd.scan[b, i] = False
        # commander: target and radar mode; the new target is broadcast at once
        start_cmd = choosing[COMMANDER, b, i] and alive
        if start_cmd:
            action = pal.action[COMMANDER, b, i]
            pal.target[b, i] = commander.choose_target(
                b, i, action, st.x, st.y, st.team, st.alive, per.known, per.x, per.y, per.urgent_attacker,
                per.last_shooter, per.named_target, per.named_time,
            )  # fmt: skip
            pal.lock[b, i] = commander.locks_radar(action)
        target = pal.target[b, i]
        if alive:
            cmd.radar_turn[b, i] = commander.radar_turn(
                b, i, target, pal.lock[b, i], st.x, st.y, st.radar_heading, per.known, per.x, per.y,
                tac.radar_lock_factor,
            )  # fmt: skip
        cmd.set_radar_turn[b, i] = alive
        cmd.message[b, i] = comms.encode(target if start_cmd else -1, pal.help_attacker[b, i] if alive else -1)
        pal.help_attacker[b, i] = -1
        # driver: one set of orders when the action starts (setTurnRight + setAhead)
        if choosing[DRIVER, b, i] and alive:
            if key < 0:
                key = rng.stream_key(st.seed[b], st.battle_id[b], rng.PROGRAM, st.total_turns[b])
            turn, distance, idle = driver.plan_move(
                b, i, pal.action[DRIVER, b, i], st.x, st.y, st.heading, st.team, per.known, per.x, per.y, tac,
                rng.uniform_of_key(key, i * _DRIVER_LANES), rng.uniform_of_key(key, i * _DRIVER_LANES + 1),
            )  # fmt: skip
            cmd.body_turn[b, i] = turn
            cmd.set_body_turn[b, i] = True
            cmd.distance[b, i] = distance
            cmd.set_distance[b, i] = True
            pal.driver_idle[b, i] = idle
        # gunner: turn toward the aim every turn, fire once
        if choosing[GUNNER, b, i] and alive:
            pal.gun_fired[b, i] = False
            pal.gun_slot[b, i] = -1
        has_aim = False
        if pal.active[GUNNER, b, i]:
            ax, ay, has_aim = gunner.aim_point(
                b, i, pal.action[GUNNER, b, i], target, st.x, st.y, st.time, st.width, st.height, st.team,
                per.known, per.x, per.y, per.heading, per.velocity, per.seen_time, tac.fire_power,
            )  # fmt: skip
            gun_turn, fire = gunner.gun_orders(
                b, i, ax, ay, has_aim, pal.gun_fired[b, i], st.x, st.y, st.gun_heading, st.gun_heat, st.alive,
                tac.aim_tolerance_deg,
            )  # fmt: skip
            if alive:
                cmd.gun_turn[b, i] = gun_turn
                cmd.set_gun_turn[b, i] = True
            cmd.fire[b, i] = fire
        pal.gun_has_aim[b, i] = has_aim
        cmd.fire_power[b, i] = tac.fire_power
        # gun and radar turn independently of the body (DESIGN §3.2)
        cmd.adjust_gun_for_body[b, i] = True
        cmd.set_adjust_gun_for_body[b, i] = True
        cmd.adjust_radar_for_gun[b, i] = True
        cmd.set_adjust_radar_for_gun[b, i] = True
        cmd.adjust_radar_for_body[b, i] = True
        cmd.set_adjust_radar_for_body[b, i] = True


@jit
def bullet_hits(b: int, team, bullet_victim, bullet_owner, hits_enemy, hits_teammate) -> None:
    """``_bullet_hits``: ``hits_enemy[b, i]`` / ``hits_teammate[b, i]`` = robot i's bullets that hit an
    enemy / a teammate this turn (friendly fire exists in Robocode, spec §6.5)."""
    for i in range(team.shape[1]):
        hits_enemy[b, i] = 0
        hits_teammate[b, i] = 0
    for k in range(bullet_victim.shape[1]):
        victim = bullet_victim[b, k]
        if victim >= 0:
            owner = bullet_owner[b, k]
            if team[b, owner] == team[b, victim]:
                hits_teammate[b, owner] += 1
            else:
                hits_enemy[b, owner] += 1


@jit
def after_turn(b: int, st, ev, scripted, pal, per, tac, rep, full: bool) -> None:
    """``PalPrograms.after_turn`` for battle b: perception, completions, Eq. 2 rewards, Table 2 states.

    Args:
        st: ``ArenaArrays`` after the turn. ev: ``EventArrays`` of the turn. scripted: ``[B, N]`` bool,
            robots run by the sample team (their messages are ignored). pal, per: updated in place.
        tac: ``TacticsValues``. rep: ``ReportArrays``; row ``b`` of every field is written (without
            ``full``, ``state_index`` only where it is read).
        full: every robot's Table 2 state (the env's observation) and the perception of scripted robots,
            as the torch programs compute them. Without it (the fused loop), only what is read later:
            the states of PAL robots with an agent that completed its action (Eq. 1's next state) or
            chooses next turn (about 22% of robot-turns in ``experiment=paper``), and no perception of
            scripted robots (their commands are the sample team's).
    """
    n = st.x.shape[1]
    perception_rules.observe(
        b, st.x, st.y, st.heading, st.velocity, st.energy, st.alive, st.team, st.time, ev.scanned, ev.scan_bearing,
        ev.scan_distance, ev.bullet_victim, ev.bullet_owner, ev.bullet_damage, ev.message, scripted, per.known,
        per.x, per.y, per.heading, per.velocity, per.energy, per.seen_time, per.last_damage, per.last_shooter,
        per.urgent_time, per.urgent_attacker, per.normal_time, per.named_target, per.named_time, full,
    )  # fmt: skip
    bullet_hits(b, st.team, ev.bullet_victim, ev.bullet_owner, rep.hits_enemy, rep.hits_teammate)
    # a bullet of >= help_damage from an enemy: cry for help in the next message (DESIGN §3.3)
    hits.last_slot(b, ev.bullet_victim, ev.bullet_owner, ev.bullet_damage, tac.help_damage, st.team, pal.help_attacker)
    round_end = ev.round_decided[b]
    can_act_battle = not st.round_over[b]
    for i in range(n):
        # gunner's bullet
        if ev.fired[b, i] and pal.active[GUNNER, b, i]:
            pal.gun_slot[b, i] = ev.fired_slot[b, i]
            pal.gun_fired[b, i] = True
        ended = gunner.bullet_ended(b, pal.gun_slot[b, i], ev.bullet_victim, ev.bullet_missed, ev.bullet_hit_bullet)
        terminal_now = ev.died[b, i] or (round_end and st.alive[b, i])
        for r in range(NUM_ROLES):
            if pal.active[r, b, i]:
                pal.elapsed[r, b, i] += 1
                pal.hits[r, b, i] += rep.hits_teammate[b, i] if r == DRIVER else rep.hits_enemy[b, i]
        for r in range(NUM_ROLES):
            elapsed = pal.elapsed[r, b, i]
            if r == COMMANDER:
                done = commander.completed(b, elapsed, pal.target[b, i], st.alive, tac.commander_turns)
            elif r == DRIVER:
                done = driver.completed(
                    b, i, elapsed, pal.driver_idle[b, i], st.distance_remaining, st.body_turn_remaining,
                    ev.wall_hit, ev.ram_victim, tac,
                )  # fmt: skip
            else:
                done = gunner.completed(
                    pal.action[GUNNER, b, i], elapsed, pal.gun_fired[b, i], ended, pal.gun_has_aim[b, i], tac
                )
            active = pal.active[r, b, i]
            term = active and terminal_now
            comp = active and (done or term)
            sign = -1.0 if r == DRIVER else 1.0
            base = st.energy[b, i] - pal.energy_begin[r, b, i] + sign * HIT_REWARD_SCALE * float(pal.hits[r, b, i])
            rep.completed[r, b, i] = comp
            rep.terminal[r, b, i] = term
            rep.reward[r, b, i] = base if comp else 0.0
            pal.active[r, b, i] = active and not comp
            rep.choose[r, b, i] = not pal.active[r, b, i] and st.alive[b, i] and can_act_battle
        needed = full
        if not scripted[b, i]:
            for r in range(NUM_ROLES):
                needed = needed or rep.completed[r, b, i] or rep.choose[r, b, i]
        if needed:
            rep.state_index[b, i] = perception_rules.table2_state(
                b, i, st.time, st.energy, st.x, st.y, st.team, per.known, per.x, per.y, per.last_damage,
                per.urgent_time, per.normal_time, tac,
            )  # fmt: skip


@jit
def observation(b: int, st, per, tac, out) -> None:
    """``PalPrograms.observation`` for battle b: ``out[b, i]`` = robot i's Table 2 state now."""
    for i in range(st.x.shape[1]):
        out[b, i] = perception_rules.table2_state(
            b, i, st.time, st.energy, st.x, st.y, st.team, per.known, per.x, per.y, per.last_damage,
            per.urgent_time, per.normal_time, tac,
        )  # fmt: skip
