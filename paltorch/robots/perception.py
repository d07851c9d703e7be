"""What a PAL robot knows: radar tracks, team messages, hits taken, and the Table 2 state.

A robot knows another robot only through its own scans (DESIGN §3.3 [A]): for every observer i and
robot j the last scanned position, heading, velocity, energy and time. Tracks of dead robots are
dropped (Robocode announces every death). Teammates are tracked the same way. Everything is
``[B, N]`` or ``[B, N, N]`` (observer, other), updated once per turn from ``TurnEvents``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import torch
from torch import Tensor

from paltorch.arena import mathfn
from paltorch.arena.events import TurnEvents
from paltorch.arena.rules.teams import inbox
from paltorch.arena.state import ArenaState
from paltorch.robots import comms, hits
from paltorch.robots.tactics import Tactics

NEVER = -(2**40)  # time of an event that never happened (older than any "recent" window)

# Table 2 thresholds (paper/pal2014.yaml `states`)
LOW_ENERGY = 25.0  # LowNRG: energy > 25 -> 0, else 1
TEAM_NEAR = 200.0  # NearnessToTeam: mean distance < 200 -> 0
TEAM_FAR = 400.0  # ... <= 400 -> 1, else 2
ENEMY_SPREAD = 200.0  # NMEgrouping: spread < 200 -> 0, else 1
# Table 2 radices, in index order: LowNRG, BigDamage, TargetRequests, NearnessToTeam, NMEgrouping
STATE_RADICES = (2, 2, 3, 3, 2)
NUM_STATES = 72  # 2 * 2 * 3 * 3 * 2


@dataclass
class Perception:
    """Per-robot knowledge (observer i, other robot j)."""

    known: Tensor  # [B, N, N] bool, i has scanned j this round and j is alive
    x: Tensor  # [B, N, N] j's centre when i last scanned it, px
    y: Tensor  # [B, N, N]
    heading: Tensor  # [B, N, N] j's body heading then, rad
    velocity: Tensor  # [B, N, N] j's velocity then, px/turn
    energy: Tensor  # [B, N, N] j's energy then
    seen_time: Tensor  # [B, N, N] int64 round time of that scan
    last_damage: Tensor  # [B, N] damage of the most recent bullet that hit i this round (0 = never)
    last_shooter: Tensor  # [B, N] int64 last enemy whose bullet hit i, -1
    urgent_time: Tensor  # [B, N] int64 time i last received a help message, NEVER
    urgent_attacker: Tensor  # [B, N] int64 attacker named in that message, -1
    normal_time: Tensor  # [B, N] int64 time i last received a target message, NEVER
    named_target: Tensor  # [B, N, N] int64 latest target teammate j named to i, -1
    named_time: Tensor  # [B, N, N] int64 when, NEVER

    @classmethod
    def empty(cls, b: int, n: int, dtype: torch.dtype, device=None) -> Perception:
        pair = torch.zeros(b, n, n, dtype=dtype, device=device)
        never = torch.full((b, n), NEVER, dtype=torch.int64, device=device)
        none = torch.full((b, n), -1, dtype=torch.int64, device=device)
        return cls(
            known=torch.zeros(b, n, n, dtype=torch.bool, device=device),
            x=pair, y=pair.clone(), heading=pair.clone(), velocity=pair.clone(), energy=pair.clone(),
            seen_time=torch.full((b, n, n), NEVER, dtype=torch.int64, device=device),
            last_damage=torch.zeros(b, n, dtype=dtype, device=device), last_shooter=none,
            urgent_time=never, urgent_attacker=none.clone(), normal_time=never.clone(),
            named_target=torch.full((b, n, n), -1, dtype=torch.int64, device=device),
            named_time=torch.full((b, n, n), NEVER, dtype=torch.int64, device=device),
        )  # fmt: skip

    def reset_where(self, mask: Tensor) -> Perception:
        """Forgets everything in the battles ``mask [B]`` (a new round starts new programs)."""
        idx = mask.nonzero()[:, 0]  # [M] fresh rows for those battles only
        fresh = Perception.empty(idx.numel(), self.known.shape[1], self.x.dtype, self.x.device)
        return Perception(
            **{f.name: getattr(self, f.name).index_put((idx,), getattr(fresh, f.name)) for f in fields(self)}
        )


def relations(team: Tensor) -> tuple[Tensor, Tensor]:
    """``[B, N, N]`` (enemy, teammate) masks of observer i and robot j (a robot is neither to itself)."""
    n = team.shape[-1]
    same = team[..., :, None] == team[..., None, :]
    eye = torch.eye(n, dtype=torch.bool, device=team.device)
    return ~same, same & ~eye


def observe(p: Perception, state: ArenaState, events: TurnEvents) -> Perception:
    """Updates the knowledge with one turn's events; ``state`` is the arena after that turn."""
    t = state.time  # [B]
    tb = t[:, None, None]
    # scans (ScannedRobotEvent): the position follows from the observer's pose, bearing and distance
    seen = events.scanned  # [B, N, N]
    angle = state.heading[..., :, None] + events.scan_bearing  # [B, N, N]
    sx = state.x[..., :, None] + events.scan_distance * torch.sin(angle)
    sy = state.y[..., :, None] + events.scan_distance * torch.cos(angle)
    other = lambda v: v[..., None, :].expand_as(seen)  # noqa: E731  [B, N] of j -> [B, N, N]
    alive_j = state.alive[..., None, :]  # [B, 1, N]
    p = replace(
        p,
        known=(p.known | seen) & alive_j,  # RobotDeathEvent drops the track
        x=torch.where(seen, sx, p.x),
        y=torch.where(seen, sy, p.y),
        heading=torch.where(seen, other(state.heading), p.heading),
        velocity=torch.where(seen, other(state.velocity), p.velocity),
        energy=torch.where(seen, other(state.energy), p.energy),
        seen_time=torch.where(seen, tb.expand_as(seen), p.seen_time),
    )
    # bullet hits taken (HitByBulletEvent): the largest of this turn's hits counts as the latest
    n = state.num_robots
    victim = events.bullet_victim  # [B, K]
    damage = hits.largest_damage(victim, events.bullet_damage, n)  # [B, N]
    was_hit = hits.last_slot(victim, victim >= 0, n) >= 0  # [B, N]
    shooter_team = torch.gather(state.team, 1, events.bullet_owner)  # [B, K]
    victim_team = torch.gather(state.team, 1, victim.clamp(min=0))
    last_enemy_slot = hits.last_slot(victim, shooter_team != victim_team, n)  # [B, N]
    shooter = torch.gather(events.bullet_owner, 1, last_enemy_slot.clamp(min=0))  # [B, N]
    p = replace(
        p,
        last_damage=torch.where(was_hit, damage, p.last_damage),
        last_shooter=torch.where(last_enemy_slot >= 0, shooter, p.last_shooter),
    )
    # messages sent at t-1, received now (MessageEvent); several senders: the lowest index wins
    box = inbox(events.message, state.team, state.alive)  # [B, N(recipient), N(sender)]
    target, attacker = comms.decode(box, n)
    has_help, has_target = attacker >= 0, target >= 0
    first_help = torch.argmax(has_help.to(torch.int8), dim=-1, keepdim=True)  # [B, N, 1]
    got_help, got_target = has_help.any(-1), has_target.any(-1)  # [B, N]
    p = replace(
        p,
        urgent_time=torch.where(got_help, t[:, None], p.urgent_time),
        urgent_attacker=torch.where(got_help, torch.gather(attacker, -1, first_help).squeeze(-1), p.urgent_attacker),
        normal_time=torch.where(got_target, t[:, None], p.normal_time),
        named_target=torch.where(has_target, target, p.named_target),
        named_time=torch.where(has_target, tb.expand_as(has_target), p.named_time),
    )
    return p


def distances_to_tracks(p: Perception, state: ArenaState) -> Tensor:
    """``[B, N, N]`` distance from observer i's current centre to j's last known position."""
    return mathfn.hypot(p.x - state.x[..., :, None], p.y - state.y[..., :, None])


def mean_position(p: Perception, which: Tensor) -> tuple[Tensor, Tensor, Tensor]:
    """Mean last known position of the known robots in ``which [B, N, N]``; ``[B, N]`` x, y, any."""
    sel = p.known & which
    count = sel.sum(-1)  # [B, N]
    w = sel.to(p.x.dtype)
    denom = count.clamp(min=1).to(p.x.dtype)
    return (p.x * w).sum(-1) / denom, (p.y * w).sum(-1) / denom, count > 0


def closest(p: Perception, state: ArenaState, which: Tensor) -> Tensor:
    """``[B, N]`` int64 the known robot in ``which`` nearest to each observer, -1 if none."""
    sel = p.known & which
    d = torch.where(sel, distances_to_tracks(p, state), torch.inf)
    return torch.where(sel.any(-1), d.argmin(-1), -1)


def table2_state(p: Perception, state: ArenaState, tactics: Tactics) -> Tensor:
    """``[B, N]`` int64 Table 2 state index in [0, 72) (mixed radix ``STATE_RADICES``; DESIGN §3.3)."""
    enemy, mate = relations(state.team)
    t = state.time[:, None]  # [B, 1]
    low = (state.energy <= LOW_ENERGY).to(torch.int64)
    big = (p.last_damage >= tactics.help_damage).to(torch.int64)
    requests = torch.where(
        t - p.urgent_time < tactics.recent_turns, 2, torch.where(t - p.normal_time < tactics.recent_turns, 1, 0)
    )
    mates = p.known & mate
    mate_count = mates.sum(-1)
    mean_mate_distance = torch.where(mates, distances_to_tracks(p, state), 0.0).sum(-1) / mate_count.clamp(min=1)
    near = torch.where(
        mate_count == 0,
        2,
        torch.where(mean_mate_distance < TEAM_NEAR, 0, torch.where(mean_mate_distance <= TEAM_FAR, 1, 2)),
    )
    mx, my, _ = mean_position(p, enemy)
    enemies = p.known & enemy
    enemy_count = enemies.sum(-1)
    sq = (p.x - mx[..., None]) ** 2 + (p.y - my[..., None]) ** 2
    spread = torch.sqrt(torch.where(enemies, sq, 0.0).sum(-1) / enemy_count.clamp(min=1))
    grouping = ((enemy_count >= 2) & (spread >= ENEMY_SPREAD)).to(torch.int64)
    index = torch.zeros_like(low)
    for value, radix in zip((low, big, requests, near, grouping), STATE_RADICES, strict=True):
        index = index * radix + value
    return index
