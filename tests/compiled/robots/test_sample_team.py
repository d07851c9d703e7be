"""The compiled MyFirstTeam against the torch ``SampleTeamPrograms``, from the same state (style.md 4.16).

Battles of the torch env against the static opponent, random PAL actions; at many turns the torch
programs' state before ``after_turn``, the arena state and the events of the turn are captured, and
one robot turn runs in both programs from the same converted inputs. Every program field and every
command field is compared by name; value fields that the compiled port leaves at their idle value
(see its module docstring) are compared where they are read.
"""

from __future__ import annotations

import copy
from dataclasses import fields

import numpy as np
import pytest
import torch
from torchrl.envs.utils import step_mdp

from paltorch.arena.commands import Commands
from paltorch.compiled.layout import (
    SAMPLE_FIELDS,
    arena_arrays,
    command_arrays,
    event_arrays,
    sample_arrays,
)
from paltorch.compiled.robots import sample_team as compiled
from paltorch.envs import BattleEnv
from paltorch.robots.programs import NUM_ACTIONS, ROLES

pytestmark = pytest.mark.slow  # heavy: in CI and the full run, not in `-m "not slow"`

B = 6
# each command value and the flag under which the engine reads it
VALUE_FLAGS = {
    "distance": "set_distance",
    "body_turn": "set_body_turn",
    "gun_turn": "set_gun_turn",
    "radar_turn": "set_radar_turn",
    "max_velocity": "set_max_velocity",
    "max_turn_rate": "set_max_turn_rate",
    "fire_power": "fire",
}


def capture(seed: int, robocode_names: bool, turns: int, every: int):
    """``(programs before after_turn, state after the turn, events)`` every ``every`` turns of a random rollout."""
    env = BattleEnv(num_battles=B, opponent="static", seed=seed, robocode_names=robocode_names, backend="torch")
    g = torch.Generator().manual_seed(seed)
    td = env.reset()
    cases = []
    for t in range(turns):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        pre = copy.deepcopy(env.sample) if t % every == every - 1 else None
        out = env.step(td)
        if pre is not None:
            cases.append((pre, copy.deepcopy(env.state), copy.deepcopy(env.last_events)))
        td = env.maybe_reset(step_mdp(out))
    return cases


@pytest.fixture(scope="module")
def cases():
    return capture(3, True, 140, 2) + capture(11, False, 80, 2)


def run_compiled(pre, state, events, full: bool = True):
    """One robot turn of the compiled programs (``full``: also MyFirstLeader's program for PAL leaders)."""
    sam, nxt = sample_arrays(pre), command_arrays(pre.next)
    st, ev = arena_arrays(state), event_arrays(events)
    for b in range(B):
        compiled.after_turn(b, st, ev, sam, nxt, scripted_of(state), full)
    return sam, nxt


def run_both(pre, state, events):
    """One robot turn of the torch programs and of the compiled ones from the same inputs."""
    ref = copy.deepcopy(pre)
    ref.after_turn(state, events)
    sam, nxt = run_compiled(pre, state, events)
    return ref, sam, nxt


def scripted_of(state) -> np.ndarray:
    """``[B, N]`` the sample team's robots: the opponent, the team of the last robot."""
    return (state.team == state.team[:, -1:]).numpy()


def seen_of(pre, state, events) -> np.ndarray:
    """``[B, N, N]`` the leaders' enemy scans of the turn (where the compiled port computes positions)."""
    leader = state.is_leader & ~state.is_droid & state.alive
    return (events.scanned & ~pre.believed_mate & leader[..., None]).numpy()


def assert_commands(ref: Commands, nxt, tag="", rows=None):
    """Every field of ``nxt`` as torch's; values where not set are idle in the battles ``rows`` (default all)."""
    want = command_arrays(ref)
    rows = np.ones(nxt.fire.shape[0], dtype=bool) if rows is None else rows
    for f in fields(Commands):
        a, c = getattr(want, f.name), getattr(nxt, f.name)
        if f.name in VALUE_FLAGS:
            flag = getattr(want, VALUE_FLAGS[f.name])
            np.testing.assert_allclose(c[flag], a[flag], rtol=0, atol=1e-9, err_msg=f"{tag} {f.name}")
            assert (c[rows][~flag[rows]] == 0.0).all(), f"{tag} {f.name}: idle value where not set"
        else:
            np.testing.assert_array_equal(c, a, err_msg=f"{tag} {f.name}")


def assert_programs(ref, sam, seen, tag=""):
    want = sample_arrays(ref)
    for name in SAMPLE_FIELDS:
        a, c = getattr(want, name), getattr(sam, name)
        if name in ("scan_x", "scan_y"):  # slot 1 only where seen (module docstring), 0 elsewhere
            np.testing.assert_allclose(c[:, :, 0], a[:, :, 0], rtol=0, atol=1e-9, err_msg=f"{tag} {name}")
            np.testing.assert_allclose(c[:, :, 1][seen], a[:, :, 1][seen], rtol=0, atol=1e-9, err_msg=f"{tag} {name}")
            assert (c[:, :, 1][~seen] == 0.0).all()
        elif a.dtype == np.float64:
            np.testing.assert_allclose(c, a, rtol=0, atol=1e-9, err_msg=f"{tag} {name}")
        else:
            np.testing.assert_array_equal(c, a, err_msg=f"{tag} {name}")


def test_after_turn_matches_torch(cases):
    cover = dict(hit=0, multi_scan=0, queued=0, stale=0, dead_droid=0, fire=0, aim=0, sent=0, turn=0)
    for pre, state, events in cases:
        ref, sam, nxt = run_both(pre, state, events)
        tag = f"turn {state.time.tolist()}"
        assert_commands(ref.next, nxt, tag)
        assert_programs(ref, sam, seen_of(pre, state, events), tag)
        leader = state.is_leader & ~state.is_droid
        droid = state.is_droid
        now = state.time[:, None, None]
        seen = torch.from_numpy(seen_of(pre, state, events))
        cover["hit"] += int((leader & state.alive & (ref.hit_bearing != pre.hit_bearing)).sum())
        cover["turn"] += int(ref.next.set_body_turn.sum())
        cover["multi_scan"] += int((seen.sum(-1) >= 2).sum())
        cover["queued"] += int((ref.queue_valid.sum(-1) >= 2).sum())
        cover["stale"] += int((pre.queue_valid & (pre.queue_time <= now - compiled.MAX_EVENT_STACK)).sum())
        cover["dead_droid"] += int((droid & ~state.alive).sum())
        cover["fire"] += int(ref.next.fire.sum())
        cover["aim"] += int(ref.next.set_gun_turn.sum())
        cover["sent"] += int((ref.next.message >= 0).sum())
    assert all(v > 0 for v in cover.values()), cover


def test_the_fused_loops_programs_give_the_same_scripted_rows(cases):
    """Without ``full`` (the fused loop) only the sample team's own robots run its programs: their
    commands (what the env copies), the leaders' and the droids' program fields are those of the
    full run, bit for bit."""
    skipped = 0
    for pre, state, events in cases:
        sam, nxt = run_compiled(pre, state, events, full=True)
        fast_sam, fast_nxt = run_compiled(pre, state, events, full=False)
        rows = scripted_of(state)
        leaders = rows & (state.is_leader & ~state.is_droid).numpy()
        for f in fields(Commands):
            np.testing.assert_array_equal(getattr(fast_nxt, f.name)[rows], getattr(nxt, f.name)[rows], err_msg=f.name)
        for name in SAMPLE_FIELDS:
            own = rows if name.startswith(("droid_", "queue_")) or name == "believed_mate" else leaders
            np.testing.assert_array_equal(getattr(fast_sam, name)[own], getattr(sam, name)[own], err_msg=name)
        pal_leader = (state.is_leader & ~state.is_droid & state.alive).numpy() & ~rows
        skipped += int(pal_leader.sum())
    assert skipped > 0  # the PAL teams' leaders were skipped


def test_hand_made_ties_and_deaths(cases):
    """Scans of equal distance (the PROGRAM-stream key decides), equal queue keys (argsort's stable order),
    and a dead leader and droid in every battle that has a queued position or an undispatched scan."""
    tried = 0
    for pre, state, events in cases:
        seen = torch.from_numpy(seen_of(pre, state, events))
        many = (seen.sum(-1) >= 2).nonzero()
        if len(many) == 0 or tried == 10:
            continue
        ev = copy.deepcopy(events)
        for b, i in many.tolist():
            js = seen[b, i].nonzero()[:, 0]
            ev.scan_distance[b, i, js] = ev.scan_distance[b, i, js[0]] + 0.5 * (js % 2).double()  # within 1 px
        pre = copy.deepcopy(pre)
        pre.sent_order[:] = 0.00125  # every received position of a slot under one key
        ref, sam, nxt = run_both(pre, state, ev)
        assert_commands(ref.next, nxt, "ties")
        assert_programs(ref, sam, seen.numpy(), "ties")
        dead = copy.deepcopy(state)
        for b in range(B):  # the sample team's leader and its first droid with queued positions
            team1 = (dead.team[b] == dead.team[b, -1]).nonzero()[:, 0]
            lead = int(team1[dead.is_leader[b, team1]][0])
            queued = team1[pre.queue_valid[b, team1].any(-1)]
            dead.alive[b, lead] = False
            if len(queued):
                dead.alive[b, int(queued[0])] = False
        ref, sam, nxt = run_both(pre, dead, ev)
        assert_commands(ref.next, nxt, "dead")
        assert_programs(ref, sam, seen_of(pre, dead, ev), "dead")
        tried += 1
    assert tried >= 5


def test_start_round_for_some_battles(cases):
    """Fresh programs and the leaders' first execute() in the restarted battles only; the others untouched."""
    pre, state, _ = cases[len(cases) // 2]
    mask = torch.tensor([True, False, True, False, False, True])
    ref = copy.deepcopy(pre)
    ref.start_round(mask, state)
    sam, nxt, st = sample_arrays(pre), command_arrays(pre.next), arena_arrays(state)
    for b in mask.nonzero()[:, 0].tolist():
        compiled.start_round(b, sam, nxt, st)
    # torch writes its start commands' values in every robot's row; the engine reads them under the flags
    assert_commands(ref.next, nxt, "start", rows=mask.numpy())
    for name in SAMPLE_FIELDS:
        np.testing.assert_array_equal(getattr(sam, name), getattr(sample_arrays(ref), name), err_msg=name)
    assert bool(pre.queue_valid[~mask].any() | pre.scan_valid[~mask].any()), "the kept battles hold program state"
    assert nxt.set_radar_turn[mask.numpy()].sum() == 6 and nxt.distance[0, 5] == compiled.LEG


def test_fresh_is_the_event_age_rule():
    assert [compiled.fresh(t, 10) for t in (10, 9, 8)] == [True, True, False]
