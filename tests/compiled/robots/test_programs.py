"""Compiled PAL programs against ``PalPrograms`` from the same inputs, turn by turn (style.md 4.16).

A torch ``BattleEnv`` plays six battles (static and learning opponents) with random actions; at
every turn the inputs are captured (the arena, a copy of the programs, the actions and the
choosing masks; after the turn the events), the torch methods and the compiled functions run on
the same converted inputs, and every output and every program / perception field is compared by
name: ints and bools exactly, floats to 1e-9. Energies are cut in two battles so that robots die
and rounds end within the run. The rollout also counts the cases it went through, so that a
test fails if a case stops being covered.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections import Counter

import numpy as np
import pytest
import torch

from paltorch.arena.commands import Commands
from paltorch.compiled import layout
from paltorch.compiled.robots import programs as cprog
from paltorch.envs import BattleEnv
from paltorch.robots import comms
from paltorch.robots.programs import NUM_ACTIONS, ROLES, PalPrograms
from paltorch.robots.roles import gunner

B = 6
TURNS = 200
CUT_BATTLES = (0, 3)  # energies cut to 10 % at round time 30: deaths and round ends come early
ANGLE_COMMANDS = ("body_turn", "gun_turn", "radar_turn")


def _numpy(value):
    return value.numpy() if isinstance(value, torch.Tensor) else value


class Record:
    """Mismatches, half-turn flips and covered cases of the rollout."""

    def __init__(self) -> None:
        self.mismatches: list[str] = []
        self.flips: list[str] = []
        self.cases: Counter = Counter()
        self.compared = 0

    def same(self, where: str, got, expected) -> None:
        """Exact for ints / bools, 1e-9 for floats (inf must be inf)."""
        got, expected = np.asarray(_numpy(got)), np.asarray(_numpy(expected))
        self.compared += 1
        if got.shape != expected.shape or got.dtype != expected.dtype:
            self.mismatches.append(f"{where}: {got.dtype}{got.shape} vs {expected.dtype}{expected.shape}")
            return
        if got.dtype == np.float64:
            bad = ~np.isclose(got, expected, rtol=0.0, atol=1e-9)
            bad &= ~((got == expected) & np.isinf(expected))
        else:
            bad = got != expected
        if bad.any():
            idx = tuple(np.argwhere(bad)[0])
            self.mismatches.append(f"{where} at {idx}: {got[idx]!r} vs torch {expected[idx]!r} ({int(bad.sum())} bad)")

    def same_angle(self, where: str, got, expected) -> np.ndarray:
        """As ``same``, but a half turn may come out as +pi in one engine and -pi in the other (a 1-ulp
        ``atan2`` difference across ``normal_relative_angle``'s cut at +-pi); each such case is recorded."""
        got, expected = np.asarray(got), np.asarray(expected)
        half = np.isclose(np.abs(got), math.pi, rtol=0, atol=1e-12) & np.isclose(
            np.abs(expected), math.pi, rtol=0, atol=1e-12
        )
        flip = half & (np.sign(got) != np.sign(expected))
        for idx in np.argwhere(flip):
            self.flips.append(f"{where} at {tuple(idx)}: {got[tuple(idx)]!r} vs torch {expected[tuple(idx)]!r}")
        self.same(where, np.where(flip, expected, got), expected)
        return flip


def _report_arrays(b: int, n: int) -> layout.ReportArrays:
    role, robot = (3, b, n), (b, n)
    return layout.ReportArrays(
        completed=np.zeros(role, bool), terminal=np.zeros(role, bool), reward=np.full(role, np.nan),
        choose=np.zeros(role, bool), state_index=np.full(robot, -1, np.int64),
        hits_enemy=np.full(robot, -1, np.int64), hits_teammate=np.full(robot, -1, np.int64),
    )  # fmt: skip


def _poisoned_commands(b: int, n: int) -> layout.CommandArrays:
    """Command buffers full of garbage: the compiled commands must write every field."""
    cmd = layout.command_arrays(Commands.idle(b, n))
    for a in cmd:
        a[...] = True if a.dtype == np.bool_ else 7
    return cmd


def _clone(programs: PalPrograms) -> PalPrograms:
    """A copy of torch programs with their own tensors (``copy.deepcopy``, ten times faster)."""
    out = copy.copy(programs)
    for name, value in vars(programs).items():
        if isinstance(value, dict):
            setattr(out, name, {k: v.clone() for k, v in value.items()})
        elif isinstance(value, torch.Tensor):
            setattr(out, name, value.clone())
    p = programs.perception
    out.perception = type(p)(**{f.name: getattr(p, f.name).clone() for f in dataclasses.fields(p)})
    return out


def _compare_programs(rec: Record, where: str, pal: layout.PalArrays, per: layout.PerceptionArrays, ref: PalPrograms):
    expected = layout.pal_arrays(ref)
    for name in layout.PAL_FIELDS:
        rec.same(f"{where} pal.{name}", getattr(pal, name), getattr(expected, name))
    expected_per = layout.perception_arrays(ref.perception)
    for name in layout.PERCEPTION_FIELDS:
        rec.same(f"{where} perception.{name}", getattr(per, name), getattr(expected_per, name))


def _commands_turn(rec: Record, step: int, env: BattleEnv, actions: dict, choose: dict, tac) -> PalPrograms:
    """Torch ``commands`` and the compiled one from the same programs; returns the torch programs after it."""
    s0 = env.state
    st, pal, per = layout.arena_arrays(s0), layout.pal_arrays(env.pal), layout.perception_arrays(env.pal.perception)
    ref = _clone(env.pal)
    c_ref = ref.commands(s0, actions, choose)
    cmd = _poisoned_commands(B, env.num_robots)
    acts = np.stack([actions[r].numpy() for r in ROLES])
    chs = np.stack([choose[r].numpy() for r in ROLES])
    for b in range(B):
        cprog.commands(b, st, pal, per, tac, acts, chs, cmd, env.scripted.numpy(), True)
    expected = layout.command_arrays(c_ref)
    for name in layout.COMMAND_FIELDS:
        got, want = getattr(cmd, name), getattr(expected, name)
        if name in ("distance", *ANGLE_COMMANDS):  # values count only where set (else Commands.idle's 0)
            mask = getattr(expected, "set_" + name)
            want = np.where(mask, want, 0.0)
            if name in ANGLE_COMMANDS:
                rec.same_angle(f"turn {step} cmd.{name}", got, want)
                continue
        rec.same(f"turn {step} cmd.{name}", got, want)
    _compare_programs(rec, f"turn {step} commands", pal, per, ref)
    # observation of the same state
    out = np.full(st.x.shape, -1, np.int64)
    for b in range(B):
        cprog.observation(b, st, per, tac, out)
    rec.same(f"turn {step} observation", out, env.pal.observation(s0))
    # cases
    pal_robot = ~env.scripted
    alive = s0.alive & pal_robot
    for r in ROLES:
        start = choose[r] & alive
        for a in range(NUM_ACTIONS[r]):
            rec.cases[f"{r} action {a}"] += int((start & (actions[r] == a)).sum())
    start_cmd = choose["commander"] & alive
    rec.cases["target chosen"] += int((start_cmd & (ref.target >= 0)).sum())
    rec.cases["no target known"] += int((start_cmd & (ref.target < 0)).sum())
    rec.cases["radar lock"] += int((alive & torch.isfinite(c_ref.radar_turn)).sum())
    rec.cases["radar sweep"] += int((alive & torch.isinf(c_ref.radar_turn)).sum())
    rec.cases["lock without a known target"] += int((alive & ref.lock & torch.isinf(c_ref.radar_turn)).sum())
    _, attacker = comms.decode(c_ref.message, env.num_robots)
    rec.cases["help sent"] += int((alive & (attacker >= 0)).sum())
    start_drv = choose["driver"] & alive
    moving = (actions["driver"] >= 1) & (actions["driver"] <= 3)
    rec.cases["move with nothing known"] += int((start_drv & moving & ref.driver_idle).sum())
    rec.cases["move toward known robots"] += int((start_drv & moving & ~ref.driver_idle).sum())
    lead = ref.active["gunner"] & (ref.action["gunner"] == gunner.LEAD_TARGET) & ref.gun_has_aim
    rec.cases["lead intercept"] += int((lead & alive).sum())
    rec.cases["fire"] += int((c_ref.fire & pal_robot).sum())
    return ref


def _after_turn(rec: Record, step: int, env: BattleEnv, ref: PalPrograms, tac) -> None:
    """Torch ``after_turn`` and the compiled one from the programs after this turn's commands."""
    s1, events = env.state, env.last_events
    st, ev = layout.arena_arrays(s1), layout.event_arrays(events)
    pal, per = layout.pal_arrays(ref), layout.perception_arrays(ref.perception)
    report = ref.after_turn(s1, env.lineup.pal_view(events))
    rep = _report_arrays(B, env.num_robots)
    scripted = env.scripted.numpy()
    for b in range(B):
        cprog.after_turn(b, st, ev, scripted, pal, per, tac, rep, True)
    for k, r in enumerate(ROLES):
        for name in ("completed", "terminal", "reward", "choose"):
            rec.same(f"turn {step} report.{name}[{r}]", getattr(rep, name)[k], getattr(report, name)[r])
    for name in ("state_index", "hits_enemy", "hits_teammate"):
        rec.same(f"turn {step} report.{name}", getattr(rep, name), getattr(report, name))
    _compare_programs(rec, f"turn {step} after_turn", pal, per, ref)
    # the reference replays the env's own programs
    for r in ROLES:
        rec.same(f"turn {step} env.pal.active[{r}]", env.pal.active[r], ref.active[r])
    # cases
    pal_robot = ~env.scripted
    done = report.completed
    t = s1.time[:, None]
    rec.cases["help received"] += int((pal_robot & (ref.perception.urgent_time == t)).sum())
    rec.cases["scripted message ignored"] += int((env.scripted & (events.message >= 0)).sum())
    target = ref.target
    target_dead = (target >= 0) & ~torch.gather(s1.alive, 1, target.clamp(min=0))
    rec.cases["commander done: target dead"] += int((done["commander"] & target_dead & pal_robot).sum())
    ended = gunner.bullet_ended(ref.gun_slot, events)
    rec.cases["gunner done: bullet ended"] += int((done["gunner"] & ended & pal_robot).sum())
    died = events.died & pal_robot
    round_end = events.round_decided[:, None] & s1.alive & pal_robot
    for r in ROLES:
        rec.cases["terminal on death"] += int((report.terminal[r] & died).sum())
        rec.cases["terminal on round end"] += int((report.terminal[r] & round_end).sum())
    for r in ("commander", "gunner"):
        rec.cases["reward with enemy hits"] += int((done[r] & (ref.hits[r] > 0) & pal_robot).sum())
    rec.cases["reward with teammate hits"] += int((done["driver"] & (ref.hits["driver"] > 0) & pal_robot).sum())
    rec.cases["hits on enemies"] += int(report.hits_enemy[pal_robot].sum())
    rec.cases["hits on teammates"] += int(report.hits_teammate[pal_robot].sum())


def _start_round(rec: Record, step: int, env: BattleEnv, ended: PalPrograms, reset: torch.Tensor) -> None:
    """Compiled ``start_round`` on the programs of the ended round against the env's fresh ones."""
    pal, per = layout.pal_arrays(ended), layout.perception_arrays(ended.perception)
    for b in torch.nonzero(reset)[:, 0].tolist():
        cprog.start_round(b, pal, per)
        rec.cases["round restarted"] += 1
    _compare_programs(rec, f"turn {step} start_round", pal, per, env.pal)


@pytest.fixture(scope="module")
def rollout() -> Record:
    env = BattleEnv(num_battles=B, opponent=["static", "learning"] * 3, seed=11, backend="torch")
    tac = layout.tactics_values(env.tactics)
    g = torch.Generator().manual_seed(5)
    rec = Record()
    td = env.reset()
    cut = torch.zeros(B, dtype=torch.bool)
    cut[list(CUT_BATTLES)] = True
    for step in range(TURNS):
        s = env.state
        weaken = cut & (s.time == 30)
        if weaken.any():
            env.state = s.replace(energy=torch.where(weaken[:, None], s.energy * 0.1, s.energy))
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        actions = {r: env._flat(td[r, "action"]) for r in ROLES}
        choose = {r: env._choose[r].clone() for r in ROLES}
        ref = _commands_turn(rec, step, env, actions, choose, tac)
        out = env.step(td)
        _after_turn(rec, step, env, ref, tac)
        reset = env.state.round_done
        td = env.maybe_reset(env._step_mdp(out))
        if reset.any():
            _start_round(rec, step, env, ref, reset)
    return rec


def test_every_output_and_field_matches_torch(rollout):
    assert rollout.compared > 80 * TURNS
    assert not rollout.mismatches, "\n".join(rollout.mismatches[:20])


@pytest.mark.parametrize(
    "case",
    [f"{r} action {a}" for r in ROLES for a in range(NUM_ACTIONS[r])]
    + [
        "target chosen", "no target known", "commander done: target dead", "help sent", "help received",
        "scripted message ignored", "radar lock", "radar sweep", "lock without a known target",
        "move with nothing known", "move toward known robots", "lead intercept", "fire", "gunner done: bullet ended",
        "terminal on death", "terminal on round end", "reward with enemy hits", "reward with teammate hits",
        "hits on enemies", "hits on teammates", "round restarted",
    ],
)  # fmt: skip
def test_the_rollout_covers(rollout, case):
    assert rollout.cases[case] > 0, dict(rollout.cases)


def test_half_turn_flips_are_rare_and_only_half_turns(rollout):
    """The only accepted difference: a wanted turn of exactly half a circle, whose sign depends on the
    last bit of ``atan2`` (torch's SLEEF vs the compiled engine's; see programs.py)."""
    assert len(rollout.flips) <= 5, "\n".join(rollout.flips)


def test_start_round_gives_the_programs_of_a_new_instance():
    """``start_round`` of one battle: ``PalPrograms.__init__`` / ``Perception.empty`` values, the others untouched."""
    env = BattleEnv(num_battles=3, opponent="learning", seed=2, backend="torch")
    env.reset()
    g = torch.Generator().manual_seed(1)
    used = _clone(env.pal)
    for r in ROLES:
        used.action[r] = torch.randint(NUM_ACTIONS[r], used.action[r].shape, generator=g)
        used.active[r] = torch.ones_like(used.active[r])
        used.elapsed[r] = used.elapsed[r] + 3
        used.energy_begin[r] = used.energy_begin[r] + 50.0
        used.hits[r] = used.hits[r] + 2
    used.target[...] = 4
    used.gun_slot[...] = 9
    used.help_attacker[...] = 7
    used.perception.known[...] = True
    used.perception.x[...] = 12.5
    used.perception.seen_time[...] = 40
    pal, per = layout.pal_arrays(used), layout.perception_arrays(used.perception)
    cprog.start_round(1, pal, per)
    expected = _clone(used)
    expected.start_round(torch.tensor([False, True, False]))
    rec = Record()
    _compare_programs(rec, "start_round", pal, per, expected)
    assert not rec.mismatches, rec.mismatches
    assert pal.target[1].tolist() == [-1] * 10 and pal.target[0].tolist() == [4] * 10
