"""B battles of ``BattleEnv`` in the compiled engine: one call = one turn of programs, arena and rewards.

``CompiledBattles`` owns every buffer (the arena, the commands, the events, the PAL programs and
their perception, the MyFirstTeam programs, the per-round figures and the env's outputs) as
preallocated numpy arrays; ``step`` and ``reset`` run one kernel over the battles, split into
contiguous ranges on ``numba.get_num_threads()`` threads (``jit.over_battles``), and allocate
nothing. Per battle the turn is ``BattleEnv._step``'s recipe: the PAL programs turn the chosen
actions into commands, the sample team's pending commands replace those of the robots it runs, the
arena plays the turn (``paltorch.compiled.arena.step.step_battle``), then the PAL robots observe it
and complete their actions (Eq. 2 rewards) and the sample team reacts. Torch sees the buffers
without copies (``state``, ``events``); ``BattleEnv`` copies the outputs it returns.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
import torch

from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState
from paltorch.compiled import layout
from paltorch.compiled.arena import spawn as arena_spawn
from paltorch.compiled.arena import step as arena_step
from paltorch.compiled.arena.jit import jit_inline, jit_nogil, over_battles
from paltorch.compiled.robots import programs as pal_programs
from paltorch.compiled.robots import sample_team
from paltorch.compiled.robots.features import features_of
from paltorch.robots.features import num_features
from paltorch.robots.perception import Perception

NUM_ROLES = 3

# What BattleEnv reports besides the PAL report: the round figures of its "robots" group, the winner,
# done / truncated, and the agents that choose at the next step.
ENV_FIELDS = (
    "energy_start",  # [B, N] energy at the round's start
    "energy_final",  # [B, N] energy at the decisive turn (frozen after it)
    "turns_fought",  # [B, N] int64 turns alive before the decision
    "shots",  # [B, N] int64 bullets fired this round
    "hits",  # [B, N] int64 bullets that hit an enemy this round
    "teammate_hits",  # [B, N] int64 bullets that hit a teammate this round
    "winner",  # [B] int64 of the round: 0 none / draw, 1 team 0, 2 team 1
    "done",  # [B] bool, the round (and its tail) is over
    "truncated",  # [B] bool, cut at max_round_turns
    "choosing",  # [3, B, N] bool, PAL agents that choose a new action at the next step
    "actions",  # [3, B, N] int64, the actions the policy wrote (read where choosing)
    "scripted",  # [B, N] bool, robots run by the sample team (fixed)
    "fought",  # [B, N] bool scratch: alive before the turn and the round undecided
)
EnvArrays = namedtuple("EnvArrays", ENV_FIELDS)


@jit_inline
def copy_commands(b: int, i: int, src, dst) -> None:
    """Robot ``i``'s commands of ``src`` into ``dst`` (every ``Commands`` field)."""
    dst.distance[b, i] = src.distance[b, i]
    dst.set_distance[b, i] = src.set_distance[b, i]
    dst.body_turn[b, i] = src.body_turn[b, i]
    dst.set_body_turn[b, i] = src.set_body_turn[b, i]
    dst.gun_turn[b, i] = src.gun_turn[b, i]
    dst.set_gun_turn[b, i] = src.set_gun_turn[b, i]
    dst.radar_turn[b, i] = src.radar_turn[b, i]
    dst.set_radar_turn[b, i] = src.set_radar_turn[b, i]
    dst.max_velocity[b, i] = src.max_velocity[b, i]
    dst.set_max_velocity[b, i] = src.set_max_velocity[b, i]
    dst.max_turn_rate[b, i] = src.max_turn_rate[b, i]
    dst.set_max_turn_rate[b, i] = src.set_max_turn_rate[b, i]
    dst.fire_power[b, i] = src.fire_power[b, i]
    dst.fire[b, i] = src.fire[b, i]
    dst.adjust_gun_for_body[b, i] = src.adjust_gun_for_body[b, i]
    dst.set_adjust_gun_for_body[b, i] = src.set_adjust_gun_for_body[b, i]
    dst.adjust_radar_for_gun[b, i] = src.adjust_radar_for_gun[b, i]
    dst.set_adjust_radar_for_gun[b, i] = src.set_adjust_radar_for_gun[b, i]
    dst.adjust_radar_for_body[b, i] = src.adjust_radar_for_body[b, i]
    dst.set_adjust_radar_for_body[b, i] = src.set_adjust_radar_for_body[b, i]
    dst.scan[b, i] = src.scan[b, i]
    dst.message[b, i] = src.message[b, i]


@jit_inline
def start_stats(b: int, st, env) -> None:
    """The round figures of battle ``b`` at its start (``BattleEnv._start_stats``)."""
    for i in range(st.x.shape[1]):
        env.energy_start[b, i] = st.energy[b, i]
        env.energy_final[b, i] = st.energy[b, i]
        env.turns_fought[b, i] = 0
        env.shots[b, i] = 0
        env.hits[b, i] = 0
        env.teammate_hits[b, i] = 0


@jit_inline
def reset_battle(b: int, st, positions, pal, per, sam, nxt, rep, tac, env, restart: bool) -> None:
    """``BattleEnv._reset`` for battle ``b``: a new round (if ``restart``) and the reset output."""
    n = st.x.shape[1]
    if restart:
        arena_spawn.start_round(b, st, positions, False)
        env.winner[b] = 0
        pal_programs.start_round(b, pal, per)
        sample_team.start_round(b, sam, nxt, st)
        start_stats(b, st, env)
        for r in range(NUM_ROLES):
            for i in range(n):
                env.choosing[r, b, i] = st.alive[b, i] and not st.round_over[b] and not env.scripted[b, i]
    for r in range(NUM_ROLES):
        for i in range(n):
            rep.completed[r, b, i] = False
            rep.terminal[r, b, i] = False
            rep.reward[r, b, i] = 0.0
    pal_programs.observation(b, st, per, tac, rep.state_index)
    env.done[b] = False
    env.truncated[b] = False


@jit_inline
def step_battle(b: int, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns: int,
                full: bool) -> None:  # fmt: skip
    """``BattleEnv._step`` for battle ``b``: programs, the arena's turn, perception and rewards
    (``full``: every field as the env gives it; without it, only what the fused loop reads later:
    ``programs.commands``, ``programs.after_turn``)."""
    n = st.x.shape[1]
    # programs at robot time t: the PAL agents' commands, the sample team's pending ones
    pal_programs.commands(b, st, pal, per, tac, env.actions, env.choosing, cmd, env.scripted, full)
    for i in range(n):
        if env.scripted[b, i]:
            copy_commands(b, i, nxt, cmd)
        env.fought[b, i] = st.alive[b, i] and not st.round_over[b]
    was_decided = st.round_over[b]
    # the turn
    arena_step.step_battle(b, st, cmd, ev, scratch)
    # the PAL robots observe it and complete their actions; the winner; the sample team reacts
    pal_programs.after_turn(b, st, ev, env.scripted, pal, per, tac, rep, full)
    if ev.round_decided[b]:
        team = ev.winner_team[b]
        env.winner[b] = 0 if team < 0 else (1 if team == 0 else 2)
    sample_team.after_turn(b, st, ev, sam, nxt, env.scripted, full)
    # the round figures (BattleEnv._step) and the agents that choose next
    for i in range(n):
        if env.fought[b, i]:
            env.turns_fought[b, i] += 1
        if not was_decided:
            env.energy_final[b, i] = st.energy[b, i]
        if ev.fired[b, i]:
            env.shots[b, i] += 1
        env.hits[b, i] += rep.hits_enemy[b, i]
        env.teammate_hits[b, i] += rep.hits_teammate[b, i]
        for r in range(NUM_ROLES):
            pal_agent = not env.scripted[b, i]
            rep.completed[r, b, i] = rep.completed[r, b, i] and pal_agent
            rep.terminal[r, b, i] = rep.terminal[r, b, i] and pal_agent
            env.choosing[r, b, i] = rep.choose[r, b, i] and pal_agent
            if not pal_agent:
                rep.reward[r, b, i] = 0.0
    done = st.round_over[b] and st.time[b] >= st.decided_turn[b] + st.round_tail_turns[b]
    env.done[b] = done
    env.truncated[b] = (not done) and max_round_turns > 0 and st.time[b] >= max_round_turns


@jit_nogil
def _step_range(st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, lo: int, hi: int) -> None:
    """``step_battle`` of battles ``lo .. hi - 1``."""
    for b in range(lo, hi):
        step_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, True)


@jit_nogil
def _reset_range(st, positions, pal, per, sam, nxt, rep, tac, env, mask, lo: int, hi: int) -> None:
    """``reset_battle`` of battles ``lo .. hi - 1``."""
    for b in range(lo, hi):
        reset_battle(b, st, positions, pal, per, sam, nxt, rep, tac, env, mask[b])


class CompiledBattles:
    """The buffers and kernels of ``BattleEnv(backend="numba")`` (see the module docstring).

    Args:
        state: the torch arena of round 0 (``Lineup.new_state``), copied into the buffers.
        pal, sample: fresh torch ``PalPrograms`` / ``SampleTeamPrograms`` (their layout and initial
            values; ``sample.believed_mate`` must be set).
        scripted: ``[B, N]`` bool robots run by the sample team.
        tactics: ``Tactics``. max_round_turns: truncation (None: never).
    """

    def __init__(self, state: ArenaState, pal, sample, scripted: torch.Tensor, tactics, max_round_turns) -> None:
        b, n = state.num_battles, state.num_robots
        k = state.bullet_active.shape[1]
        self.st = layout.arena_arrays(state)
        self.cmd = layout.command_arrays(sample.next)  # overwritten every turn
        self.ev = layout.empty_events(b, n, k)
        self.scratch = arena_step.make_scratch(b, n, k)
        self.pal = layout.pal_arrays(pal)
        self.per = layout.perception_arrays(pal.perception)
        self.sam = layout.sample_arrays(sample)
        self.nxt = layout.command_arrays(sample.next)
        self.rep = layout.ReportArrays(
            completed=np.zeros((NUM_ROLES, b, n), np.bool_),
            terminal=np.zeros((NUM_ROLES, b, n), np.bool_),
            reward=np.zeros((NUM_ROLES, b, n), np.float64),
            choose=np.zeros((NUM_ROLES, b, n), np.bool_),
            state_index=np.zeros((b, n), np.int64),
            hits_enemy=np.zeros((b, n), np.int64),
            hits_teammate=np.zeros((b, n), np.int64),
        )
        f, i64, bo = np.float64, np.int64, np.bool_
        self.env = EnvArrays(
            energy_start=np.zeros((b, n), f), energy_final=np.zeros((b, n), f),
            turns_fought=np.zeros((b, n), i64), shots=np.zeros((b, n), i64), hits=np.zeros((b, n), i64),
            teammate_hits=np.zeros((b, n), i64), winner=np.zeros(b, i64), done=np.zeros(b, bo),
            truncated=np.zeros(b, bo), choosing=np.zeros((NUM_ROLES, b, n), bo),
            actions=np.zeros((NUM_ROLES, b, n), i64), scripted=layout.numpy_of(scripted.to(torch.bool)),
            fought=np.zeros((b, n), bo),
        )  # fmt: skip
        self.tac = layout.tactics_values(tactics)
        self.max_round_turns = np.int64(0 if max_round_turns is None else max_round_turns)
        self._positions = np.full((b, n, 3), np.nan)  # random placement (the env never gives positions)
        self._all = np.ones(b, np.bool_)
        self._views()

    def _views(self) -> None:
        """Torch views (no copies) of the arena, the last turn's events and the PAL robots' perception."""
        self.state = layout.tensors_of(self.st, ArenaState)
        self.events = layout.tensors_of(self.ev, TurnEvents)
        self.perception = layout.tensors_of(self.per, Perception)

    def __getstate__(self) -> dict:
        d = dict(self.__dict__)
        for view in ("state", "events", "perception"):  # rebuilt on load so that they alias the buffers again
            d.pop(view)
        return d

    def __setstate__(self, d: dict) -> None:
        self.__dict__.update(d)
        b, n = self.st.x.shape
        # the turn's working memory carries nothing between turns: fresh (older checkpoints' lacks fields)
        self.scratch = arena_step.make_scratch(b, n, self.st.bullet_active.shape[1])
        self._views()

    def reset(self, mask: np.ndarray | None = None) -> None:
        """Restarts the battles ``mask [B]`` (all if None) and writes the reset output of every battle."""
        mask = self._all if mask is None else np.ascontiguousarray(mask, dtype=np.bool_)
        over_battles(_reset_range, self.st.x.shape[0], self.st, self._positions, self.pal, self.per, self.sam,
                     self.nxt, self.rep, self.tac, self.env, mask)  # fmt: skip

    def features(self, width: float, height: float) -> np.ndarray:
        """``[B, N, F]`` float32 feature vectors of the robots after the last turn
        (``paltorch.robots.features``), in a new array (the env hands it out without a copy)."""
        b, n = self.st.x.shape
        out = np.empty((b, n, num_features(n // 2)), np.float32)
        features_of(self, float(width), float(height), out)
        return out

    def step(self) -> None:
        """One turn of every battle with the actions in ``env.actions`` (read where ``env.choosing``)."""
        over_battles(_step_range, self.st.x.shape[0], self.st, self.cmd, self.ev, self.scratch, self.pal, self.per,
                     self.sam, self.nxt, self.rep, self.tac, self.env, self.max_round_turns)  # fmt: skip
