"""Robocode's sample team ``sampleteam.MyFirstTeam`` for one battle, scalar; twin of ``paltorch.robots.sample_team``.

The same state machines, event rules and message encoding as ``SampleTeamPrograms`` (read its
docstring), one battle at a time: the state is a ``SampleArrays`` (``paltorch.compiled.layout``),
the commands a ``CommandArrays`` row. Where it differs from the torch class, in values that no
rule ever reads:

- a command's value is written only where its flag is set (``distance`` where ``set_distance``,
  ``fire_power`` where ``fire``, ...); elsewhere it keeps ``Commands.idle``'s 0. The torch class
  fills every robot's row (the droid's gun angle even where no queued position exists); the
  engine reads a value only under its flag (``paltorch.arena.step``), so this saves an ``atan2``
  per robot and turn;
- ``scan_x`` / ``scan_y`` of slot 1 (time t) are the computed position only for the leaders' enemy
  scans (``seen``), 0 elsewhere; the torch class computes the formula for every (robot, robot)
  pair, scanned or not, but reads it only where ``scan_valid`` is set, and that is a subset of
  ``seen``. This saves a sine and a cosine per pair and turn.

The torch sorts become scalar loops with the same tie rule: ``argsort(stable=True)`` picks the
smallest key, the lowest index among equal keys; ``argmax`` of a flag the first set index (0 if
none). The droid's queue is rebuilt in place (no scratch): the old entries are partitioned stably
(valid first), the new ones inserted after the valid ones; the result is the torch ``keep``
compaction of ``[old queue][new messages]`` entry by entry, invalid entries included.
"""

from __future__ import annotations

import math

from paltorch.arena.commands import NO_MESSAGE
from paltorch.arena.constants import HALF_PI
from paltorch.compiled.arena.angles import normal_relative_angle_degrees, to_degrees, to_radians
from paltorch.compiled.arena.fdlibm import atan2
from paltorch.compiled.arena.jit import jit, jit_inline
from paltorch.compiled.arena.rng import PROGRAM, stream_key, uniform_of_key
from paltorch.robots.sample_team import (
    _NEVER,
    _ORDER_SCALE,
    _SCAN_ORDER_LANES,
    DROID_FIRE_POWER,
    DROID_FIRING,
    DROID_IDLE,
    DROID_TURNING,
    LEADER_AHEAD,
    LEADER_BACK,
    LEG,
    MAX_EVENT_STACK,
    MAX_ROBOTS,
    OLDER_BITS,
    RADAR_SPIN,
)

__all__ = ["MAX_ROBOTS", "after_turn", "droids", "fresh", "idle_commands", "leaders", "start_round"]

# Compile time: numba lowers a function that takes the four state namedtuples (121 arrays) slowly
# (seconds per function, most of it LLVM, growing faster than the number of arrays), so only the
# entry points take them; ``droids`` and ``leaders`` take the arrays they read and write.


@jit
def fresh(time: int, now: int) -> bool:
    """An event of robot time ``time`` is still queued at robot time ``now`` (``EventQueue.clear(now - 2)``)."""
    return time > now - MAX_EVENT_STACK


@jit_inline
def idle_commands(b, nxt) -> None:
    """``Commands.idle`` in every robot's row of battle ``b``: nothing set, values 0, no message."""
    for i in range(nxt.distance.shape[1]):
        nxt.distance[b, i] = 0.0
        nxt.set_distance[b, i] = False
        nxt.body_turn[b, i] = 0.0
        nxt.set_body_turn[b, i] = False
        nxt.gun_turn[b, i] = 0.0
        nxt.set_gun_turn[b, i] = False
        nxt.radar_turn[b, i] = 0.0
        nxt.set_radar_turn[b, i] = False
        nxt.max_velocity[b, i] = 0.0
        nxt.set_max_velocity[b, i] = False
        nxt.max_turn_rate[b, i] = 0.0
        nxt.set_max_turn_rate[b, i] = False
        nxt.fire_power[b, i] = 0.0
        nxt.fire[b, i] = False
        nxt.adjust_gun_for_body[b, i] = False
        nxt.set_adjust_gun_for_body[b, i] = False
        nxt.adjust_radar_for_gun[b, i] = False
        nxt.set_adjust_radar_for_gun[b, i] = False
        nxt.adjust_radar_for_body[b, i] = False
        nxt.set_adjust_radar_for_body[b, i] = False
        nxt.scan[b, i] = False
        nxt.message[b, i] = NO_MESSAGE


@jit_inline
def start_round(b, sam, nxt, st) -> None:
    """``SampleTeamPrograms.start_round`` for battle ``b``: fresh programs (``believed_mate`` is kept)
    and their first ``execute()`` at time 0: each leader's ``setTurnRadarRight(10000); ahead(100)``."""
    n = sam.leader_phase.shape[1]
    for i in range(n):
        sam.leader_phase[b, i] = LEADER_AHEAD
        sam.turning[b, i] = False
        sam.hit_time[b, i] = _NEVER
        sam.hit_bearing[b, i] = 0.0
        sam.droid_phase[b, i] = DROID_IDLE
        for slot in range(2):
            for j in range(n):
                sam.scan_valid[b, i, slot, j] = False
                sam.scan_x[b, i, slot, j] = 0.0
                sam.scan_y[b, i, slot, j] = 0.0
                sam.scan_order[b, i, slot, j] = 0.0
                sam.sent_x[b, i, slot, j] = 0.0
                sam.sent_y[b, i, slot, j] = 0.0
                sam.sent_order[b, i, slot, j] = 0.0
        for q in range(sam.queue_x.shape[2]):
            sam.queue_x[b, i, q] = 0.0
            sam.queue_y[b, i, q] = 0.0
            sam.queue_time[b, i, q] = 0
            sam.queue_valid[b, i, q] = False
    idle_commands(b, nxt)
    for i in range(n):
        if st.is_leader[b, i] and not st.is_droid[b, i]:
            nxt.radar_turn[b, i] = RADAR_SPIN
            nxt.set_radar_turn[b, i] = True
            nxt.distance[b, i] = LEG
            nxt.set_distance[b, i] = True


@jit_inline
def after_turn(b, st, ev, sam, nxt, scripted, full: bool) -> None:
    """``SampleTeamPrograms.after_turn`` for battle ``b``: the events of the last turn in, the commands of
    this robot time out (every robot's row of ``nxt``). The droids read the leaders' last messages first.

    ``full``: MyFirstLeader's program also for the leaders of PAL teams, as torch computes it (their
    commands are discarded: the env copies ``nxt`` only for the ``scripted [B, N]`` robots); the fused
    loop runs it only for scripted leaders."""
    idle_commands(b, nxt)
    droids(
        b, st.time, st.team, st.alive, st.is_droid, st.gun_turn_remaining, st.x, st.y, st.gun_heading, ev.message,
        sam.droid_phase, sam.sent_x, sam.sent_y, sam.sent_order,
        sam.queue_x, sam.queue_y, sam.queue_time, sam.queue_valid,
        nxt.fire, nxt.fire_power, nxt.gun_turn, nxt.set_gun_turn,
    )  # fmt: skip
    leaders(
        b, st.time, st.seed, st.battle_id, st.total_turns, st.is_leader, st.is_droid, st.alive, st.x, st.y,
        st.heading, st.body_turn_remaining, st.distance_remaining,
        ev.bullet_victim, ev.bullet_hit_bearing, ev.scanned, ev.scan_bearing, ev.scan_distance,
        sam.leader_phase, sam.turning, sam.hit_time, sam.hit_bearing,
        sam.scan_valid, sam.scan_x, sam.scan_y, sam.scan_order, sam.sent_x, sam.sent_y, sam.sent_order,
        sam.believed_mate,
        nxt.distance, nxt.set_distance, nxt.radar_turn, nxt.set_radar_turn, nxt.body_turn, nxt.set_body_turn,
        nxt.message, scripted, full,
    )  # fmt: skip


# ---------------------------------------------------------------------- MyFirstDroid
@jit
def _message_code(message, team, alive, b, i) -> int:
    """The code robot ``i`` received this turn from its own leader (``inbox`` gathered at ``team``), -1 none."""
    lead = team[b, i]
    if lead != i and alive[b, i] and team[b, lead] == team[b, i]:
        return message[b, lead]
    return NO_MESSAGE


@jit
def _got(code: int, slot: int, j: int) -> bool:
    """Whether a message ``code`` reports the scan of robot ``j`` of time t - 1 (slot 0) or t (slot 1)."""
    shift = j + OLDER_BITS if slot == 0 else j
    return code >= 0 and (code >> shift) & 1 != 0


@jit
def _next_message(sent_order, b, lead, code, n, prev_key, prev_f):
    """The received position after ``(prev_key, prev_f)`` in the torch order ``argsort(slot + sent_order,
    stable=True)`` over the flat (slot, enemy) index ``f``; returns ``(key, f)``, ``f = -1`` if none is left."""
    best_key, best_f = math.inf, -1
    for slot in range(2):
        for j in range(n):
            if not _got(code, slot, j):
                continue
            key = float(slot) + sent_order[b, lead, slot, j]
            f = slot * n + j
            after = key > prev_key or (key == prev_key and f > prev_f)
            if after and (best_f < 0 or key < best_key or (key == best_key and f < best_f)):
                best_key, best_f = key, f
    return best_key, best_f


@jit
def _move_entry(qx, qy, qt, qv, b, i, src, dst) -> None:
    """Queue entry ``src`` of robot ``i`` (``queue_x, queue_y, queue_time, queue_valid``) copied to ``dst``."""
    qx[b, i, dst] = qx[b, i, src]
    qy[b, i, dst] = qy[b, i, src]
    qt[b, i, dst] = qt[b, i, src]
    qv[b, i, dst] = qv[b, i, src]


@jit
def _partition_queue(qx, qy, qt, qv, b, i) -> int:
    """Robot ``i``'s queue stably partitioned in place, valid entries first; returns their number."""
    w = 0
    for q in range(qx.shape[2]):
        if not qv[b, i, q]:
            continue
        if q > w:  # rotate [w, q] right by one: entry q to w, the invalid ones behind it keep their order
            x, y, t = qx[b, i, q], qy[b, i, q], qt[b, i, q]
            for p in range(q, w, -1):
                _move_entry(qx, qy, qt, qv, b, i, p - 1, p)
            qx[b, i, w] = x
            qy[b, i, w] = y
            qt[b, i, w] = t
            qv[b, i, w] = True
        w += 1
    return w


@jit
def droids(
    b, time, team, alive, is_droid, gun_turn_remaining, x, y, gun_heading, message,
    droid_phase, sent_x, sent_y, sent_order, queue_x, queue_y, queue_time, queue_valid,
    fire, fire_power, gun_turn, set_gun_turn,
) -> None:  # fmt: skip
    """``SampleTeamPrograms._droids`` for battle ``b``: MyFirstDroid's ``onMessageReceived`` queue, the
    blocking ``turnGunRight`` then ``fire(3)``. Torch runs the queue bookkeeping for every robot; for a
    robot that is no droid it is a no-op (no message, an empty queue, phase ``DROID_IDLE`` from
    ``start_round`` on), so only droids, living or dead, are visited."""
    n = droid_phase.shape[1]
    nq = queue_x.shape[2]
    now = time[b]
    for i in range(n):
        if not is_droid[b, i]:
            continue
        droid = is_droid[b, i] and alive[b, i]
        lead = team[b, i]
        code = _message_code(message, team, alive, b, i) if droid else NO_MESSAGE  # got = ... & droid
        # the new messages (at most QUEUE of them, all of time now); the old queue minus stale entries
        fresh_new = 0
        for slot in range(2):
            for j in range(n):
                if _got(code, slot, j):
                    fresh_new += 1
        fresh_new = min(fresh_new, nq, 2 * n)
        for q in range(nq):
            queue_valid[b, i, q] = queue_valid[b, i, q] and fresh(queue_time[b, i, q], now)
        # blocking calls: turnGunRight loops until gunTurnRemaining == 0, then fire(3) takes one turn
        phase = droid_phase[b, i]
        gun_done = phase == DROID_TURNING and gun_turn_remaining[b, i] == 0
        if gun_done:
            phase = DROID_FIRING
        elif phase == DROID_FIRING:
            phase = DROID_IDLE
        if gun_done and droid:
            fire[b, i] = True
            fire_power[b, i] = DROID_FIRE_POWER
        # a free droid handles the oldest queued position at once (same robot time)
        head = -1
        for q in range(nq):
            if queue_valid[b, i, q]:
                head = q
                break
        free = phase == DROID_IDLE and droid and (head >= 0 or fresh_new > 0)
        skip = 0  # new messages consumed by the head
        if free:
            if head >= 0:
                px, py = queue_x[b, i, head], queue_y[b, i, head]
                queue_valid[b, i, head] = False
            else:
                _, f = _next_message(sent_order, b, lead, code, n, -math.inf, -1)
                px, py = sent_x[b, lead, f // n, f % n], sent_y[b, lead, f // n, f % n]
                skip = 1
            # turnGunRight(normalRelativeAngleDegrees(toDegrees(atan2(dx, dy)) - getGunHeading())), in degrees
            theta = to_degrees(atan2(px - x[b, i], py - y[b, i]))
            gun_turn[b, i] = to_radians(normal_relative_angle_degrees(theta - to_degrees(gun_heading[b, i])))
            set_gun_turn[b, i] = True
            phase = DROID_TURNING
        # compact [old queue][new messages], in order, valid first, keeping QUEUE entries
        kept = _partition_queue(queue_x, queue_y, queue_time, queue_valid, b, i)
        count = min(fresh_new - skip, nq - kept)
        if count > 0:
            for p in range(nq - 1, kept + count - 1, -1):  # the invalid old entries move behind the new ones
                _move_entry(queue_x, queue_y, queue_time, queue_valid, b, i, p - count, p)
            key, f = -math.inf, -1
            for k in range(skip + count):
                key, f = _next_message(sent_order, b, lead, code, n, key, f)
                if k >= skip:
                    p = kept + k - skip
                    queue_x[b, i, p] = sent_x[b, lead, f // n, f % n]
                    queue_y[b, i, p] = sent_y[b, lead, f // n, f % n]
                    queue_time[b, i, p] = now
                    queue_valid[b, i, p] = True
        droid_phase[b, i] = phase if droid else DROID_IDLE


# ---------------------------------------------------------------------- MyFirstLeader
@jit
def _is_leader(is_leader, is_droid, alive, b, i) -> bool:
    """A living MyFirstLeader (``is_leader & ~is_droid & alive``)."""
    return is_leader[b, i] and not is_droid[b, i] and alive[b, i]


@jit
def leaders(
    b, time, seed, battle_id, total_turns, is_leader, is_droid, alive, x, y, heading, body_turn_remaining,
    distance_remaining, bullet_victim, bullet_hit_bearing, scanned, scan_bearing, scan_distance,
    leader_phase, turning_of, hit_time_of, hit_bearing, scan_valid, scan_x, scan_y, scan_order,
    sent_x, sent_y, sent_order, believed_mate,
    distance_of, set_distance, radar_turn, set_radar_turn, body_turn, set_body_turn, message, scripted, full,
) -> None:  # fmt: skip
    """``SampleTeamPrograms._leaders`` for battle ``b``: MyFirstLeader's ``onHitByBullet`` (the last hit of
    a turn), ``onScannedRobot`` broadcasts in Robocode's dispatch order, and ``run()``'s ahead / back loop."""
    n = leader_phase.shape[1]
    now = time[b]
    # HitByBulletEvent (priority 20) of this turn; of several, the last slot's (hits.last_slot)
    for k in range(bullet_victim.shape[1]):
        v = bullet_victim[b, k]
        if v >= 0 and _is_leader(is_leader, is_droid, alive, b, v):
            hit_bearing[b, v] = bullet_hit_bearing[b, k]
            hit_time_of[b, v] = now
    key = stream_key(seed[b], battle_id[b], PROGRAM, total_turns[b])  # the scan-order ties
    for i in range(n):
        if not full and not (scripted[b, i] and is_leader[b, i] and not is_droid[b, i]):
            continue  # not a MyFirstLeader: its scans, messages and commands are never read
        leader = _is_leader(is_leader, is_droid, alive, b, i)
        # ScannedRobotEvent (priority 10) of enemies: slot 1 -> slot 0, this turn's into slot 1
        heading_degrees = to_degrees(heading[b, i])
        for j in range(n):
            scan_valid[b, i, 0, j] = scan_valid[b, i, 1, j]
            scan_x[b, i, 0, j] = scan_x[b, i, 1, j]
            scan_y[b, i, 0, j] = scan_y[b, i, 1, j]
            scan_order[b, i, 0, j] = scan_order[b, i, 1, j]
            distance = scan_distance[b, i, j]
            seen = scanned[b, i, j] and not believed_mate[b, i, j] and leader
            ties, ex, ey = 0.0, 0.0, 0.0
            if seen:
                ties = uniform_of_key(key, _SCAN_ORDER_LANES + i * n + j)
                # in degrees, as the Java code: getHeading() + e.getBearing(), then Math.toRadians
                angle = to_radians(heading_degrees + to_degrees(scan_bearing[b, i, j]))
                ex = x[b, i] + distance * math.sin(angle)
                ey = y[b, i] + distance * math.cos(angle)
            scan_valid[b, i, 1, j] = seen
            scan_x[b, i, 1, j] = ex
            scan_y[b, i, 1, j] = ey
            scan_order[b, i, 1, j] = (distance + ties) / _ORDER_SCALE
        # onHitByBullet's turnLeft(90 - bearing): do execute() while (bodyTurnRemaining != 0)
        turning = turning_of[b, i] and body_turn_remaining[b, i] != 0 and leader
        hit_time = hit_time_of[b, i]
        hit_fresh = fresh(hit_time, now) and leader
        free = leader and not turning
        # the queue: [hit t-1] [scans t-1] [hit t] [scans t]; a hit starts a blocking turn, the scans behind wait
        old_hit = free and hit_fresh and hit_time < now
        new_hit = free and hit_fresh and hit_time == now
        start_turn = old_hit or new_hit
        if start_turn:
            body_turn[b, i] = -(HALF_PI - hit_bearing[b, i])  # turnLeft(90 - b) = turnRight(b - 90)
            set_body_turn[b, i] = True
            turning = True
            hit_time_of[b, i] = _NEVER
        turning_of[b, i] = turning
        # broadcastMessage(new Point(...)) for every dispatched scan
        code = 0
        sent = False
        for slot in range(2):
            if not free or old_hit or (slot == 1 and new_hit):
                continue
            for j in range(n):
                if scan_valid[b, i, slot, j]:
                    code |= 1 << (j + OLDER_BITS if slot == 0 else j)
                    sent = True
                    sent_x[b, i, slot, j] = scan_x[b, i, slot, j]
                    sent_y[b, i, slot, j] = scan_y[b, i, slot, j]
                    sent_order[b, i, slot, j] = scan_order[b, i, slot, j]
                    scan_valid[b, i, slot, j] = False
        if sent:
            message[b, i] = code
        # run()'s loop: ahead(100) until distanceRemaining == 0, back(100), then setTurnRadarRight(10000), ahead
        if leader and not turning and distance_remaining[b, i] == 0:
            if leader_phase[b, i] == LEADER_AHEAD:
                distance_of[b, i] = -LEG
                set_distance[b, i] = True
                leader_phase[b, i] = LEADER_BACK
            elif leader_phase[b, i] == LEADER_BACK:
                distance_of[b, i] = LEG
                set_distance[b, i] = True
                radar_turn[b, i] = RADAR_SPIN
                set_radar_turn[b, i] = True
                leader_phase[b, i] = LEADER_AHEAD
