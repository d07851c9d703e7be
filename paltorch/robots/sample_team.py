"""Robocode's sample team ``sampleteam.MyFirstTeam`` as batched per-robot state machines.

``MyFirstLeader`` (radar, 200 energy): ``while (true) { setTurnRadarRight(10000); ahead(100);
back(100); }``; ``onScannedRobot``: broadcasts the position of every enemy it scans;
``onHitByBullet``: ``turnLeft(90 - bearing)``. ``MyFirstDroid`` (no radar, 120 energy): on every
received position, ``turnGunRight(normalRelativeAngle(theta - gunHeading))`` then ``fire(3)``.

Blocking calls become phases that advance once per robot turn, with Robocode's robot-side event
rules (EventManager): a handler runs to its end before an event of the same or lower priority is
dispatched; events older than ``MAX_EVENT_STACK`` turns are dropped; when a handler ends, the next
queued event is dispatched at once, in the same turn; blocking calls are ``do execute(); while
(remaining != 0)``, so even a zero turn takes a turn. Where the port differs from the Java team:

- a position message is an int64 bit set of the enemies scanned (the arena's message slot); the
  positions ride in the team's own buffer, computed by the leader as the Java code does;
- of several HitByBulletEvents of the leader in one turn only the last is handled;
- one turn's scans are dispatched closest first (``ScannedRobotEvent.compareTo``); where Java's
  ``(int)`` of the distance difference calls two scans equal, their order (Robocode: the random
  scan order of ``getRobotsAtRandom``) is drawn from the battle's PROGRAM stream, approximately:
  the key is the distance plus a uniform number in [0, 1);
- a droid queues at most ``QUEUE`` positions (Robocode: unbounded, but only two turns' worth
  survive, at most one or two scans per enemy and turn, so 5 vs 5 stays far below the bound);
- the colour messages of ``run()`` are not sent (they change nothing but colours).

Like the Java team, the leader reports whom ``isTeammate`` does not accept, and Robocode 1.9.3.9's
names make it reject some of its own droids (``names.py``): with the PAL team listed first it
reports all four of its droids, and its droids shoot at them. ``Lineup(robocode_names=False)``
gives the team the true teams instead.

All tensors are ``[B, N]`` (or ``[B, N, ...]``); the env uses the commands of the robots it runs
with this team.
"""

from __future__ import annotations

from dataclasses import fields

import torch
from torch import Tensor

from paltorch.arena import mathfn, rng
from paltorch.arena.angles import normal_relative_angle_degrees, to_degrees, to_radians
from paltorch.arena.commands import NO_MESSAGE, Commands
from paltorch.arena.constants import DEGREES_TO_RADIANS, HALF_PI
from paltorch.arena.events import TurnEvents
from paltorch.arena.rules.teams import inbox
from paltorch.arena.state import ArenaState
from paltorch.robots import hits

MAX_EVENT_STACK = 2  # EventManager.MAX_EVENT_STACK: at robot time t, events of time <= t - 2 are dropped
RADAR_SPIN = 10000.0 * DEGREES_TO_RADIANS  # setTurnRadarRight(10000) in MyFirstLeader.run
LEG = 100.0  # ahead(100) / back(100), px
DROID_FIRE_POWER = 3.0  # fire(3) in MyFirstDroid.onMessageReceived
MAX_ROBOTS = 31  # the message holds two bits per robot id (scans of the last two turns) in an int64
OLDER_BITS = 31  # bit offset of the scans of time t - 1 in a message sent at t
QUEUE = 8  # positions a droid can hold (see the module docstring)
_ORDER_SCALE = 1e5  # > any scan distance + 1 (RADAR_SCAN_RADIUS + 1), so a slot's keys stay in [0, 1)
_SCAN_ORDER_LANES = 1 << 20  # first PROGRAM-stream lane of the scan order (the PAL programs use lower ones)

# leader phases of run()'s loop
LEADER_AHEAD, LEADER_BACK = 1, 2
# droid phases of onMessageReceived
DROID_IDLE, DROID_TURNING, DROID_FIRING = 0, 1, 2
_NEVER = -(2**40)


def fresh(time: Tensor, now: Tensor) -> Tensor:
    """Events of robot time ``time`` still queued at robot time ``now`` (EventQueue.clear(now - 2))."""
    return time > now - MAX_EVENT_STACK


class SampleTeamPrograms:
    """MyFirstLeader / MyFirstDroid for every robot of ``[B, N]``; the env picks whose commands it uses."""

    def __init__(self, b: int, n: int, dtype: torch.dtype, device, believed_mate: Tensor | None = None) -> None:
        """``believed_mate [B, N, N]``: whom each leader's ``isTeammate`` accepts (``Lineup.believed_mate``;
        default: the true teams of the state)."""
        self.believed_mate = believed_mate
        if n > MAX_ROBOTS:
            raise ValueError(f"the sample team supports at most {MAX_ROBOTS} robots per battle, got {n}")
        self.b, self.n, self.dtype, self.device = b, n, dtype, torch.device(device)
        self.reset_all()

    def reset_all(self) -> None:
        b, n, dt, dev = self.b, self.n, self.dtype, self.device
        izeros = torch.zeros(b, n, dtype=torch.int64, device=dev)
        false = torch.zeros(b, n, dtype=torch.bool, device=dev)
        self.leader_phase = izeros + LEADER_AHEAD  # [B, N] LEADER_*
        self.turning = false.clone()  # [B, N] inside onHitByBullet's turnLeft
        self.hit_time = izeros + _NEVER  # [B, N] robot time of the latest undispatched HitByBulletEvent
        self.hit_bearing = torch.zeros(b, n, dtype=dt, device=dev)  # [B, N] its bearing, rad
        # undispatched scans of enemy j by leader i: [B, N, 2, N], slot 0 = time t - 1, slot 1 = time t
        self.scan_valid = torch.zeros(b, n, 2, n, dtype=torch.bool, device=dev)
        self.scan_x = torch.zeros(b, n, 2, n, dtype=dt, device=dev)  # position the leader computed
        self.scan_y = torch.zeros(b, n, 2, n, dtype=dt, device=dev)
        self.scan_order = torch.zeros(b, n, 2, n, dtype=dt, device=dev)  # order of the scans within a turn
        self.sent_x = torch.zeros(b, n, 2, n, dtype=dt, device=dev)  # [B, N(sender), 2, N] last broadcast
        self.sent_y = torch.zeros(b, n, 2, n, dtype=dt, device=dev)
        self.sent_order = torch.zeros(b, n, 2, n, dtype=dt, device=dev)
        self.droid_phase = izeros.clone()  # [B, N] DROID_*
        self.queue_x = torch.zeros(b, n, QUEUE, dtype=dt, device=dev)  # [B, N, Q] received positions, in order
        self.queue_y = torch.zeros(b, n, QUEUE, dtype=dt, device=dev)
        self.queue_time = torch.zeros(b, n, QUEUE, dtype=torch.int64, device=dev)  # [B, N, Q] receipt time
        self.queue_valid = torch.zeros(b, n, QUEUE, dtype=torch.bool, device=dev)
        self.next = Commands.idle(b, n, dt, dev)  # what each robot sets at the current robot time

    def start_round(self, mask: Tensor, state: ArenaState) -> None:
        """New robot instances in the battles ``mask [B]`` of ``state`` (the round's start), and their
        first ``execute()`` at time 0."""
        idx = mask.nonzero()[:, 0]  # [M] restarted battles: fresh programs for those rows only
        fresh = SampleTeamPrograms(idx.numel(), self.n, self.dtype, self.device)
        for k, value in vars(fresh).items():
            if isinstance(value, Tensor):
                setattr(self, k, getattr(self, k).index_put((idx,), value))
        # run() at time 0: the leader sets setTurnRadarRight(10000); ahead(100); a droid's run() returns
        c = fresh.next
        c.radar_turn = torch.full_like(c.radar_turn, RADAR_SPIN)
        c.distance = torch.full_like(c.distance, LEG)
        leader = state.is_leader[idx] & ~state.is_droid[idx]  # [M, N]
        c.set_radar_turn, c.set_distance = leader.clone(), leader.clone()
        self.next = Commands(
            **{f.name: getattr(self.next, f.name).index_put((idx,), getattr(c, f.name)) for f in fields(Commands)}
        )

    def commands(self, state: ArenaState) -> Commands:
        """What every robot set at the current robot time (``execute()``), for the next turn."""
        return self.next

    def after_turn(self, state: ArenaState, events: TurnEvents) -> None:
        """One robot turn: the events of the last turn in, the commands of this robot time out."""
        s, now = state, state.time[:, None]  # [B, 1]
        c = Commands.idle(self.b, self.n, self.dtype, self.device)
        self._droids(s, events, s.is_droid & s.alive, now, c)  # reads the leaders' last messages first
        self._leaders(s, events, s.is_leader & ~s.is_droid & s.alive, now, c)
        self.next = c

    # ------------------------------------------------------------------ MyFirstDroid
    def _droids(self, s: ArenaState, events: TurnEvents, droid: Tensor, now: Tensor, c: Commands) -> None:
        b, n, dev = self.b, self.n, self.device
        # MessageEvents received now (time = now), in the broadcast order; only a team's leader sends,
        # and a robot's team id is its leader's index
        box = inbox(events.message, s.team, s.alive)  # [B, N(recipient), N(sender)]
        code = torch.gather(box, -1, s.team[..., None])  # [B, N, 1] from the own leader
        ids = torch.arange(n, device=dev)
        bits = torch.stack(
            [
                torch.bitwise_left_shift(torch.ones_like(ids), ids + OLDER_BITS),
                torch.bitwise_left_shift(torch.ones_like(ids), ids),
            ]
        )  # [2, N]
        got = (code[..., None] >= 0) & ((code[..., None] & bits) != 0) & droid[..., None, None]  # [B, N, 2, N]
        got = got.reshape(b, n, 2 * n)  # slot (older first), then enemy
        leader = s.team[..., None].expand(b, n, 2 * n)  # [B, N, 2N]
        sent_x = torch.gather(self.sent_x.reshape(b, n, 2 * n), 1, leader)  # the leader's payload per recipient
        sent_y = torch.gather(self.sent_y.reshape(b, n, 2 * n), 1, leader)
        sent_order = torch.gather(self.sent_order.reshape(b, n, 2 * n), 1, leader)
        slot_rank = torch.arange(2, device=dev).repeat_interleave(n).to(self.dtype)  # [2N]
        order = torch.where(got, slot_rank + sent_order, torch.inf)  # within a slot: the scan order
        rank = torch.argsort(order, dim=-1, stable=True)[..., :QUEUE]  # [B, N, Q] new messages in order
        new_valid = torch.gather(got, -1, rank)
        new_x, new_y = torch.gather(sent_x, -1, rank), torch.gather(sent_y, -1, rank)
        qx = torch.cat([self.queue_x, new_x], -1)  # [B, N, 2Q], oldest first
        qy = torch.cat([self.queue_y, new_y], -1)
        qt = torch.cat([self.queue_time, now[..., None].expand(b, n, QUEUE)], -1)
        qv = torch.cat([self.queue_valid, new_valid], -1) & fresh(qt, now[..., None])
        # blocking calls: turnGunRight loops until gunTurnRemaining == 0, then fire(3) takes one turn
        turning = self.droid_phase == DROID_TURNING
        gun_done = turning & (s.gun_turn_remaining == 0)
        phase = torch.where(
            gun_done, DROID_FIRING, torch.where(self.droid_phase == DROID_FIRING, DROID_IDLE, self.droid_phase)
        )
        c.fire = gun_done & droid
        c.fire_power = torch.full_like(c.fire_power, DROID_FIRE_POWER)
        # a free droid handles the oldest queued position at once (same robot time)
        free = (phase == DROID_IDLE) & droid & qv.any(-1)
        head = torch.argmax(qv.to(torch.int8), dim=-1, keepdim=True)  # [B, N, 1]
        px, py = torch.gather(qx, -1, head).squeeze(-1), torch.gather(qy, -1, head).squeeze(-1)
        # turnGunRight(normalRelativeAngleDegrees(toDegrees(atan2(dx, dy)) - getGunHeading())), in degrees
        theta = to_degrees(mathfn.atan2(px - s.x, py - s.y))
        c.gun_turn = to_radians(normal_relative_angle_degrees(theta - to_degrees(s.gun_heading)))
        c.set_gun_turn = free
        phase = torch.where(free, DROID_TURNING, phase)
        qv = qv & ~(free[..., None] & (torch.arange(qv.shape[-1], device=dev) == head))
        keep = torch.argsort((~qv).to(torch.int8), dim=-1, stable=True)[..., :QUEUE]  # compact, in order
        self.queue_x, self.queue_y = torch.gather(qx, -1, keep), torch.gather(qy, -1, keep)
        self.queue_time, self.queue_valid = torch.gather(qt, -1, keep), torch.gather(qv, -1, keep)
        self.droid_phase = torch.where(droid, phase, DROID_IDLE)

    # ------------------------------------------------------------------ MyFirstLeader
    def _leaders(self, s: ArenaState, events: TurnEvents, leader: Tensor, now: Tensor, c: Commands) -> None:
        n, dev = self.n, self.device
        ids = torch.arange(n, device=dev)
        # HitByBulletEvent (priority 20) of this turn; of several, the last one is kept
        last_slot = hits.last_slot(events.bullet_victim, events.bullet_victim >= 0, n)  # [B, N]
        was_hit = (last_slot >= 0) & leader
        self.hit_bearing = torch.where(
            was_hit, torch.gather(events.bullet_hit_bearing, 1, last_slot.clamp(min=0)), self.hit_bearing
        )
        self.hit_time = torch.where(was_hit, now, self.hit_time)
        # ScannedRobotEvent (priority 10) of enemies; the position as the Java code computes it.
        # The scans of t - 1 still queued move to slot 0, older ones are dropped (EventQueue.clear).
        # onScannedRobot: "if (isTeammate(e.getName())) return;" with Robocode's names (names.py)
        mate = self.believed_mate if self.believed_mate is not None else s.team[..., :, None] == s.team[..., None, :]
        enemy = ~mate  # [B, N, N]
        seen = events.scanned & enemy & leader[..., None]
        # in degrees, as the Java code: getHeading() + e.getBearing(), then Math.toRadians
        angle = to_radians(to_degrees(s.heading)[..., None] + to_degrees(events.scan_bearing))
        ex = s.x[..., None] + events.scan_distance * torch.sin(angle)
        ey = s.y[..., None] + events.scan_distance * torch.cos(angle)
        # the dispatch order of one turn's scans: ScannedRobotEvent.compareTo puts the closer robot
        # first ((int) of the distance difference, so robots within 1 px keep Robocode's random scan
        # order, drawn here from the PROGRAM stream); the key stays below 1 within a slot. Only the
        # leaders' enemy scans are ever dispatched, so only they draw (from their own lanes).
        bi, si, ti = seen.nonzero(as_tuple=True)  # [M] (battle, scanner, target)
        lanes = (_SCAN_ORDER_LANES + si * n + ti)[:, None]  # [M, 1]
        u = rng.uniform(s.seed, s.battle_id, rng.PROGRAM, s.total_turns, lanes, self.dtype, rows=bi)  # [M, 1]
        ties = torch.zeros_like(events.scan_distance).index_put_((bi, si, ti), u[:, 0])  # [B, N, N]
        scan_order = (events.scan_distance + ties) / _ORDER_SCALE
        self.scan_valid = torch.stack([self.scan_valid[:, :, 1], seen], 2)
        self.scan_x = torch.stack([self.scan_x[:, :, 1], ex], 2)
        self.scan_y = torch.stack([self.scan_y[:, :, 1], ey], 2)
        self.scan_order = torch.stack([self.scan_order[:, :, 1], scan_order], 2)
        # onHitByBullet's turnLeft(90 - bearing): do execute() while (bodyTurnRemaining != 0)
        self.turning = self.turning & (s.body_turn_remaining != 0) & leader
        hit_fresh = fresh(self.hit_time, now) & leader
        free = leader & ~self.turning
        # the queue, oldest first and by priority: [hit t-1] [scans t-1] [hit t] [scans t]; a hit
        # starts a blocking turn and the scans behind it wait
        old_hit = free & hit_fresh & (self.hit_time < now)
        new_hit = free & hit_fresh & (self.hit_time == now)
        send = (
            torch.stack([free & ~old_hit, free & ~old_hit & ~new_hit], -1)[..., None] & self.scan_valid
        )  # [B, N, 2, N]
        start_turn = old_hit | new_hit
        c.body_turn = -(HALF_PI - self.hit_bearing)  # turnLeft(90 - bearing) = turnRight(bearing - 90)
        c.set_body_turn = start_turn
        self.turning = self.turning | start_turn
        self.hit_time = torch.where(start_turn, _NEVER, self.hit_time)
        # broadcastMessage(new Point(...)) for every dispatched scan
        bits = torch.stack(
            [
                torch.bitwise_left_shift(torch.ones_like(ids), ids + OLDER_BITS),
                torch.bitwise_left_shift(torch.ones_like(ids), ids),
            ]
        )  # [2, N]
        code = (send.to(torch.int64) * bits).sum((-2, -1))
        c.message = torch.where(send.any(-1).any(-1), code, NO_MESSAGE)
        self.sent_x = torch.where(send, self.scan_x, self.sent_x)
        self.sent_y = torch.where(send, self.scan_y, self.sent_y)
        self.sent_order = torch.where(send, self.scan_order, self.sent_order)
        self.scan_valid = self.scan_valid & ~send
        # run()'s loop (it resumes once no handler runs): ahead(100) until distanceRemaining == 0,
        # back(100), then setTurnRadarRight(10000) and ahead(100) again
        moving = leader & ~self.turning & (s.distance_remaining == 0)
        to_back = moving & (self.leader_phase == LEADER_AHEAD)
        to_ahead = moving & (self.leader_phase == LEADER_BACK)
        c.distance = torch.where(to_back, -LEG, torch.full_like(c.distance, LEG))  # in the float dtype
        c.set_distance = to_back | to_ahead
        c.radar_turn = torch.full_like(c.radar_turn, RADAR_SPIN)
        c.set_radar_turn = to_ahead
        self.leader_phase = torch.where(to_back, LEADER_BACK, torch.where(to_ahead, LEADER_AHEAD, self.leader_phase))
