"""The PAL robot program: perception, the three role agents, and their Robocode commands.

Every robot of a PAL team runs three agents (commander, driver, gunner) that share its perception
and Table 2 state. An agent's action runs until it completes (DESIGN §3.4); then its Eq. 2 base
reward over the action's window is reported and the agent chooses again. All tensors are
``[B, N]`` over battles and robots (both teams: the env decides whose commands are used and whose
agents are asked to act).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor

from paltorch.arena import rng
from paltorch.arena.commands import Commands
from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState
from paltorch.robots import comms, hits
from paltorch.robots.perception import Perception, observe, relations, table2_state
from paltorch.robots.roles import commander, driver, gunner
from paltorch.robots.tactics import Tactics

ROLES = ("commander", "driver", "gunner")
NUM_ACTIONS = {"commander": commander.NUM_ACTIONS, "driver": driver.NUM_ACTIONS, "gunner": gunner.NUM_ACTIONS}
HIT_REWARD_SCALE = 16.0  # Eq. 2: 16 per bullet hit (the damage of a power-3 bullet; paper/pal2014.yaml)
_DRIVER_LANES = 2  # random numbers per robot and turn: heading, distance


@dataclass
class TurnReport:
    """What the agents learned from one turn; every field ``[B, N]``, keyed by role where a dict."""

    completed: dict[str, Tensor]  # bool, the agent's action ended this turn (terminal ones included)
    terminal: dict[str, Tensor]  # bool, it ended because the robot died or the round was decided
    reward: dict[str, Tensor]  # float, Eq. 2 base reward of the completed action (0 elsewhere)
    choose: dict[str, Tensor]  # bool, the agent chooses a new action at the next step
    state_index: Tensor  # int64 Table 2 state in [0, 72)
    hits_enemy: Tensor  # int64 this robot's bullets that hit an enemy this turn
    hits_teammate: Tensor  # int64 ... that hit a teammate this turn


class PalPrograms:
    """Batched PAL robot programs for ``[B, N]`` robots (program state restarts every round)."""

    def __init__(self, b: int, n: int, tactics: Tactics, dtype: torch.dtype, device) -> None:
        if n > comms.MAX_ROBOTS:
            raise ValueError(f"PAL robots support at most {comms.MAX_ROBOTS} robots per battle, got {n}")
        self.tactics = tactics
        self.b, self.n, self.dtype, self.device = b, n, dtype, torch.device(device)
        self.perception = Perception.empty(b, n, dtype, device)
        zeros = torch.zeros(b, n, dtype=dtype, device=device)
        izeros = torch.zeros(b, n, dtype=torch.int64, device=device)
        false = torch.zeros(b, n, dtype=torch.bool, device=device)
        self.action = {r: izeros.clone() for r in ROLES}  # [B, N] running action
        self.active = {r: false.clone() for r in ROLES}  # [B, N] an action is running
        self.elapsed = {r: izeros.clone() for r in ROLES}  # [B, N] turns it has run
        self.energy_begin = {r: zeros.clone() for r in ROLES}  # [B, N] e_begin of Eq. 2
        self.hits = {r: izeros.clone() for r in ROLES}  # [B, N] enemy hits (teammate hits: driver)
        self.target = torch.full((b, n), -1, dtype=torch.int64, device=device)  # [B, N] commander's target
        self.lock = false.clone()  # [B, N] radar lock (else sweep)
        self.driver_idle = false.clone()  # [B, N] the driver's action is "do not move"
        self.gun_fired = false.clone()  # [B, N] the gunner's shot has left the gun
        self.gun_slot = torch.full((b, n), -1, dtype=torch.int64, device=device)  # [B, N] its bullet slot
        self.gun_has_aim = false.clone()  # [B, N] the gunner had an aim point this turn
        self.help_attacker = torch.full((b, n), -1, dtype=torch.int64, device=device)  # [B, N] to broadcast
        self._locks_radar = torch.tensor(commander.LOCKS_RADAR, device=device)  # [A] radar lock per action

    def start_round(self, mask: Tensor) -> None:
        """New program instances in the battles ``mask [B]`` (spec §13.4): nothing is kept."""
        idx = mask.nonzero()[:, 0]  # [M] restarted battles: fresh programs for those rows only
        fresh = PalPrograms(idx.numel(), self.n, self.tactics, self.dtype, self.device)
        self.perception = self.perception.reset_where(mask)
        for name, value in vars(fresh).items():
            if name in ("tactics", "b", "n", "dtype", "device", "perception", "_locks_radar"):
                continue
            if isinstance(value, dict):
                setattr(self, name, {k: getattr(self, name)[k].index_put((idx,), v) for k, v in value.items()})
            else:
                setattr(self, name, getattr(self, name).index_put((idx,), value))

    def observation(self, state: ArenaState) -> Tensor:
        """``[B, N]`` int64 Table 2 state of every robot now."""
        return table2_state(self.perception, state, self.tactics)

    def commands(self, state: ArenaState, actions: dict[str, Tensor], choosing: dict[str, Tensor]) -> Commands:
        """Starts the chosen actions and turns every running action into this turn's commands.

        Args:
            state: the arena after the last turn.
            actions: role -> ``[B, N]`` int64 actions; only read where ``choosing`` is True.
            choosing: role -> ``[B, N]`` bool, the agents that start a new action now.
        """
        t, p, s = self.tactics, self.perception, state
        alive = s.alive
        for r in ROLES:
            start = choosing[r] & alive
            self.action[r] = torch.where(start, actions[r], self.action[r])
            self.active[r] = self.active[r] | start
            self.elapsed[r] = torch.where(start, 0, self.elapsed[r])
            self.energy_begin[r] = torch.where(start, s.energy, self.energy_begin[r])
            self.hits[r] = torch.where(start, 0, self.hits[r])
        c = Commands.idle(self.b, self.n, self.dtype, self.device)
        # commander: target and radar mode; the new target is broadcast at once
        start_cmd = choosing["commander"] & alive
        new_target = commander.choose_target(self.action["commander"], p, s)
        self.target = torch.where(start_cmd, new_target, self.target)
        lock = self._locks_radar[self.action["commander"]]
        self.lock = torch.where(start_cmd, lock, self.lock)
        c.radar_turn = commander.radar_turn(self.target, self.lock, p, s, t)
        c.set_radar_turn = alive.clone()
        broadcast_target = torch.where(start_cmd, self.target, -1)
        c.message = comms.encode(broadcast_target, torch.where(alive, self.help_attacker, -1))
        self.help_attacker = torch.full_like(self.help_attacker, -1)
        # driver: one set of orders when the action starts (setTurnRight + setAhead)
        start_drv = choosing["driver"] & alive
        lanes = torch.arange(self.n * _DRIVER_LANES, device=self.device).view(self.n, _DRIVER_LANES)
        u = rng.uniform(s.seed, s.battle_id, rng.PROGRAM, s.total_turns, lanes, self.dtype)  # [B, N, 2]
        turn, distance, idle = driver.plan_move(self.action["driver"], p, s, t, u)
        c.body_turn, c.set_body_turn = turn, start_drv
        c.distance, c.set_distance = distance, start_drv.clone()
        self.driver_idle = torch.where(start_drv, idle, self.driver_idle)
        # gunner: turn toward the aim every turn, fire once
        start_gun = choosing["gunner"] & alive
        self.gun_fired = self.gun_fired & ~start_gun
        self.gun_slot = torch.where(start_gun, -1, self.gun_slot)
        ax, ay, has_aim = gunner.aim_point(self.action["gunner"], self.target, p, s, t)
        gun_turn, fire = gunner.gun_orders(ax, ay, has_aim, self.gun_fired, s, t)
        self.gun_has_aim = has_aim & self.active["gunner"]
        c.gun_turn, c.set_gun_turn = gun_turn, alive & self.active["gunner"]
        c.fire = fire & self.active["gunner"]
        c.fire_power = torch.full_like(gun_turn, t.fire_power)
        # gun and radar turn independently of the body (DESIGN §3.2)
        for flag in ("adjust_gun_for_body", "adjust_radar_for_gun", "adjust_radar_for_body"):
            setattr(c, flag, torch.ones_like(alive))
            setattr(c, "set_" + flag, torch.ones_like(alive))
        return c

    def after_turn(self, state: ArenaState, events: TurnEvents) -> TurnReport:
        """Updates perception, completes actions and computes their Eq. 2 rewards."""
        t, s = self.tactics, state
        self.perception = observe(self.perception, s, events)
        enemy, mate = relations(s.team)
        hits_enemy, hits_mate = _bullet_hits(s, events)
        # a bullet of >= help_damage from an enemy: cry for help in the next message (DESIGN §3.3)
        victim = events.bullet_victim  # [B, K]
        shooter_team = torch.gather(s.team, 1, events.bullet_owner)  # [B, K]
        victim_team = torch.gather(s.team, 1, victim.clamp(min=0))  # [B, K]
        help_hit = (events.bullet_damage >= t.help_damage) & (shooter_team != victim_team)  # [B, K]
        slot = hits.last_slot(victim, help_hit, self.n)  # [B, N]
        self.help_attacker = torch.where(
            slot >= 0, torch.gather(events.bullet_owner, 1, slot.clamp(min=0)), self.help_attacker
        )
        # gunner's bullet
        self.gun_slot = torch.where(events.fired & self.active["gunner"], events.fired_slot, self.gun_slot)
        self.gun_fired = self.gun_fired | (events.fired & self.active["gunner"])
        ended = gunner.bullet_ended(self.gun_slot, events)
        round_end = events.round_decided[:, None]  # [B, 1]
        terminal_now = events.died | (round_end & s.alive)
        done = {}
        for r in ROLES:
            self.elapsed[r] = self.elapsed[r] + self.active[r].to(torch.int64)
            self.hits[r] = self.hits[r] + torch.where(self.active[r], hits_mate if r == "driver" else hits_enemy, 0)
        done["commander"] = commander.completed(self.elapsed["commander"], self.target, s.alive, t)
        done["driver"] = driver.completed(self.elapsed["driver"], self.driver_idle, s, events, t)
        done["gunner"] = gunner.completed(
            self.action["gunner"], self.elapsed["gunner"], self.gun_fired, ended, self.gun_has_aim, t
        )
        completed, terminal, reward, choose = {}, {}, {}, {}
        can_act = s.alive & ~s.round_over[:, None]
        for r in ROLES:
            term = self.active[r] & terminal_now
            comp = self.active[r] & (done[r] | term)
            sign = -1.0 if r == "driver" else 1.0
            base = s.energy - self.energy_begin[r] + sign * HIT_REWARD_SCALE * self.hits[r].to(self.dtype)
            completed[r], terminal[r] = comp, term
            reward[r] = torch.where(comp, base, 0.0)
            self.active[r] = self.active[r] & ~comp
            choose[r] = ~self.active[r] & can_act
        return TurnReport(
            completed=completed, terminal=terminal, reward=reward, choose=choose,
            state_index=self.observation(s), hits_enemy=hits_enemy, hits_teammate=hits_mate,
        )  # fmt: skip


def _bullet_hits(state: ArenaState, events: TurnEvents) -> tuple[Tensor, Tensor]:
    """``[B, N]`` int64 bullets of each robot that hit an enemy / a teammate this turn (friendly fire
    exists in Robocode, spec §6.5)."""
    victim = events.bullet_victim  # [B, K]
    hit = victim >= 0
    owner = events.bullet_owner
    same = torch.gather(state.team, 1, owner) == torch.gather(state.team, 1, victim.clamp(min=0))
    enemy_hits = torch.zeros_like(state.team).scatter_add_(1, owner, (hit & ~same).to(torch.int64))
    mate_hits = torch.zeros_like(state.team).scatter_add_(1, owner, (hit & same).to(torch.int64))
    return enemy_hits, mate_hits
