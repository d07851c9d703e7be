"""Compiled perception against the torch functions from the same inputs: Table 2 edge cases, ATen's
sum order, observe (scans, deaths, hits, messages), the message code and the hit reductions."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from paltorch.compiled import layout
from paltorch.compiled.robots import comms as ccomms
from paltorch.compiled.robots import hits as chits
from paltorch.compiled.robots import perception as cper
from paltorch.robots import comms, hits
from paltorch.robots.perception import Perception, observe, relations, table2_state
from paltorch.robots.tactics import Tactics
from tests.robots.scenes import knowing, spread_out, tracks_of_all, two_teams

T = Tactics()
TAC = layout.tactics_values(T)


def compiled_states(p: Perception, s) -> np.ndarray:
    """``table2_state`` of every robot of every battle, compiled."""
    st, per = layout.arena_arrays(s), layout.perception_arrays(p)
    out = np.full(st.x.shape, -1, dtype=np.int64)
    for b in range(out.shape[0]):
        for i in range(out.shape[1]):
            out[b, i] = cper.table2_state(
                b, i, st.time, st.energy, st.x, st.y, st.team, per.known, per.x, per.y, per.last_damage,
                per.urgent_time, per.normal_time, TAC,
            )  # fmt: skip
    return out


def assert_same_states(p: Perception, s) -> np.ndarray:
    expected = table2_state(p, s, T).numpy()
    got = compiled_states(p, s)
    np.testing.assert_array_equal(got, expected)
    return got


def test_state_of_a_robot_that_knows_nothing():
    s = two_teams(spread_out())
    got = assert_same_states(Perception.empty(1, 10, torch.float64), s)
    assert (got == 2 * 2).all()  # NearnessToTeam 2 (index 4), everything else 0


@pytest.mark.parametrize("energy", [25.01, 25.0, 3.0, 0.0, 200.0])
def test_low_energy_threshold(energy):
    s = two_teams(spread_out())
    s.energy[0, 0] = energy
    assert_same_states(Perception.empty(1, 10, torch.float64), s)


@pytest.mark.parametrize("damage", [0.0, 9.999999999999998, 10.0, 16.0])
def test_big_damage_threshold(damage):
    s = two_teams(spread_out())
    p = Perception.empty(1, 10, torch.float64)
    p.last_damage[0, 3] = damage
    assert_same_states(p, s)


@pytest.mark.parametrize(("urgent_age", "normal_age"), [(None, 0), (None, 19), (None, 20), (0, None), (19, 0), (20, 0)])
def test_target_requests_window(urgent_age, normal_age):
    s = two_teams(spread_out())
    s.time[0] = 100
    p = Perception.empty(1, 10, torch.float64)
    if urgent_age is not None:
        p.urgent_time[0, 0] = 100 - urgent_age
    if normal_age is not None:
        p.normal_time[0, 0] = 100 - normal_age
    got = assert_same_states(p, s)
    assert got[0, 0] // (3 * 2) % 3 == (
        2 if urgent_age is not None and urgent_age < 20 else 1 if normal_age is not None and normal_age < 20 else 0
    )


@pytest.mark.parametrize("distance", [0.0, 199.99999999999997, 200.0, 300.0, 400.0, 400.00000000000006, 700.0])
def test_nearness_to_team_thresholds(distance):
    """Mean distance to the known living teammates: < 200 / <= 400 / else (exact hypot values)."""
    s = two_teams(spread_out())
    x0, y0 = float(s.x[0, 0]), float(s.y[0, 0])
    p = knowing(s, {(0, 1): (x0 + distance, y0), (0, 2): (x0, y0 + distance), (0, 7): (500.0, 100.0)})
    got = assert_same_states(p, s)
    d = ((x0 + distance) - x0 + (y0 + distance) - y0) / 2  # the distances as stored
    assert got[0, 0] // 2 % 3 == (0 if d < 200 else 1 if d <= 400 else 2)


@pytest.mark.parametrize("half", [0.0, 150.0, 199.99999999999997, 200.0, 350.0])
def test_enemy_grouping_spread_threshold(half):
    """Two known enemies 2 * half apart: spread = half exactly; one enemy alone never groups."""
    s = two_teams(spread_out())
    p = knowing(s, {(0, 5): (400.0 - half, 300.0), (0, 6): (400.0 + half, 300.0), (1, 5): (10.0, 10.0)})
    got = assert_same_states(p, s)
    assert got[0, 0] % 2 == (1 if half >= 200 else 0)
    assert got[0, 1] % 2 == 0


def test_full_knowledge_of_every_observer():
    """Every robot knows every other one at its true position: all five values at once, all observers."""
    s = two_teams(spread_out())
    pairs = {}
    for i in range(10):
        pairs.update(tracks_of_all(s, i))
    p = knowing(s, pairs)
    p.last_damage[0, :] = torch.linspace(0, 20, 10, dtype=torch.float64)
    s.energy[0, ::3] = 20.0
    assert_same_states(p, s)


@pytest.mark.parametrize("n", [1, 3, 5, 10, 16, 19, 64, 255])
def test_ordered_sums_of_three_kinds_in_one_pass_bit_for_bit(n):
    """``ordered_sums`` adds each of its three kinds in ATen's order with accumulators of its own: every
    slot equals torch's ``(p.x * w).sum(-1)`` of its kind, and the counts equal torch's."""
    g = torch.Generator().manual_seed(100 + n)
    b = 30
    px = torch.rand(b, n, n, generator=g, dtype=torch.float64) * 10.0 ** torch.randint(-6, 6, (b, n, n), generator=g)
    py = torch.rand(b, n, n, generator=g, dtype=torch.float64) * 10.0 ** torch.randint(-6, 6, (b, n, n), generator=g)
    team = (torch.rand(b, n, generator=g) < 0.5).to(torch.int64)
    known = torch.rand(b, n, n, generator=g) < 0.7
    enemy, mate = relations(team)
    x = np.zeros((b, n))
    args = (x, x, team.numpy(), known.numpy(), px.numpy(), py.numpy(), 0.0, 0.0)
    for observer in range(min(n, 3)):
        got = [cper.ordered_sums(cper.ENEMY_X, cper.MATE_X, cper.ENEMY_Y, k, observer, *args) for k in range(b)]
        for slot, (p, w) in enumerate(((px, enemy), (px, mate), (py, enemy))):
            want = (p * (known & w).to(p.dtype)).sum(-1)[:, observer].numpy()
            np.testing.assert_array_equal([r[slot] for r in got], want)
        for slot, w in ((3, enemy), (4, mate)):
            assert [r[slot] for r in got] == (known & w).sum(-1)[:, observer].tolist()


@pytest.mark.parametrize("n", [1, 3, 4, 7, 8, 10, 16, 17, 33, 64, 255])
def test_torch_order_sum_is_atens_sum_bit_for_bit(n):
    """The mean positions add in ATen's order: ``(p.x * w).sum(-1)`` of random rows, every n up to 255."""
    g = torch.Generator().manual_seed(n)
    b = 40
    px = torch.rand(b, n, n, generator=g, dtype=torch.float64) * 10.0 ** torch.randint(-6, 6, (b, n, n), generator=g)
    team = torch.ones(b, n, dtype=torch.int64)
    team[:, 0] = 0  # observer 0 of each battle sees n - 1 enemies
    known = torch.rand(b, n, n, generator=g) < 0.8
    enemy, _ = relations(team)
    expected = (px * (known & enemy).to(px.dtype)).sum(-1)[:, 0].numpy()
    x = np.zeros((b, n))
    got = np.array(
        [cper.torch_order_sum(cper.ENEMY_X, k, 0, x, x, team.numpy(), known.numpy(), px.numpy(), px.numpy(), 0.0, 0.0)
         for k in range(b)]
    )  # fmt: skip
    np.testing.assert_array_equal(got, expected)
    terms = (px * (known & enemy).to(px.dtype))[:, 0].numpy()
    sequential = np.zeros(b)
    for j in range(n):
        sequential = sequential + terms[:, j]
    if n >= 8:  # the order matters: a plain running sum differs somewhere
        assert (sequential != expected).any()


def _events(b: int, n: int, k: int, g: torch.Generator) -> layout.EventArrays:
    """Random events of one turn: scans, hits (friendly fire included), messages."""
    ev = layout.empty_events(b, n, k)
    ev.scanned[...] = torch.rand(b, n, n, generator=g).numpy() < 0.3
    ev.scan_bearing[...] = np.where(ev.scanned, (torch.rand(b, n, n, generator=g).numpy() - 0.5) * 7, 0.0)
    ev.scan_distance[...] = np.where(ev.scanned, torch.rand(b, n, n, generator=g).numpy() * 900, 0.0)
    ev.bullet_owner[...] = np.arange(k) // (k // n)
    hit = torch.rand(b, k, generator=g).numpy() < 0.15
    ev.bullet_victim[...] = np.where(hit, torch.randint(n, (b, k), generator=g).numpy(), -1)
    ev.bullet_damage[...] = np.where(hit, torch.randint(1, 5, (b, k), generator=g).numpy() * 4.0, 0.0)
    target = torch.randint(-1, n, (b, n), generator=g)
    attacker = torch.where(torch.rand(b, n, generator=g) < 0.3, torch.randint(n, (b, n), generator=g), -1)
    ev.message[...] = comms.encode(target, attacker).numpy()
    return ev


def test_observe_matches_torch_on_random_turns():
    """Several turns of random events on the same perception: every field, bit for bit where no sin is
    involved and to 1e-9 for the scanned positions; without ``scripted_too``, the same PAL rows."""
    g = torch.Generator().manual_seed(7)
    s = two_teams(spread_out())
    b, n, k = 1, 10, 80
    scripted = np.zeros((b, n), dtype=bool)
    scripted[0, 5:] = True  # robots 5-9 run the sample team: their codes are not PAL messages
    p = Perception.empty(b, n, torch.float64)
    per = layout.perception_arrays(p)
    per_pal = layout.perception_arrays(Perception.empty(b, n, torch.float64))
    got_help = 0
    for turn in range(12):
        s.time[0] = turn + 1
        s.heading[0] = torch.rand(n, generator=g, dtype=torch.float64) * 6
        if turn == 6:
            s.alive[0, 2] = False  # a death drops every track of robot 2
        ev = _events(b, n, k, g)
        ev.bullet_victim[0, ev.bullet_victim[0] == 2] = -1  # the dead are not hit
        tev = layout.tensors_of(ev, layout.TurnEvents)
        view = layout.tensors_of(ev, layout.TurnEvents)
        view.message = torch.where(torch.from_numpy(scripted), -1, tev.message)
        p = observe(p, s, view)
        st = layout.arena_arrays(s)
        for target, scripted_too in ((per, True), (per_pal, False)):
            cper.observe(
                0, st.x, st.y, st.heading, st.velocity, st.energy, st.alive, st.team, st.time, ev.scanned,
                ev.scan_bearing, ev.scan_distance, ev.bullet_victim, ev.bullet_owner, ev.bullet_damage, ev.message,
                scripted, target.known, target.x, target.y, target.heading, target.velocity, target.energy,
                target.seen_time, target.last_damage, target.last_shooter, target.urgent_time,
                target.urgent_attacker, target.normal_time, target.named_target, target.named_time, scripted_too,
            )  # fmt: skip
        expected = layout.perception_arrays(p)
        pal_rows = ~scripted[0]
        for name in layout.PERCEPTION_FIELDS:
            a, e = getattr(per, name), getattr(expected, name)
            # without scripted_too (the fused loop) the PAL observers' rows are the same
            np.testing.assert_array_equal(getattr(per_pal, name)[0, pal_rows], a[0, pal_rows], err_msg=name)
            if name in ("x", "y"):
                np.testing.assert_allclose(a, e, rtol=0, atol=1e-9, err_msg=name)
                getattr(per, name)[...] = e  # go on from torch's values (no drift)
                getattr(per_pal, name)[...] = e
            else:
                np.testing.assert_array_equal(a, e, err_msg=name)
        got_help += int((per.urgent_time[0] == turn + 1).sum())
        assert_same_states(p, s)
    assert got_help > 0
    assert not per.known[0, :, 2].any()


def test_help_from_the_lowest_sender_counts():
    """Two teammates cry for help in one turn: the lowest sender's attacker is kept (torch's argmax)."""
    s = two_teams(spread_out())
    s.time[0] = 5
    b, n, k = 1, 10, 80
    ev = layout.empty_events(b, n, k)
    ev.bullet_victim[...] = -1
    ev.message[...] = -1
    ev.message[0, 3] = comms.encode(torch.tensor(7), torch.tensor(8)).item()
    ev.message[0, 1] = comms.encode(torch.tensor(-1), torch.tensor(6)).item()
    ev.message[0, 6] = comms.encode(torch.tensor(2), torch.tensor(1)).item()  # to team 1 only
    p = observe(Perception.empty(b, n, torch.float64), s, layout.tensors_of(ev, layout.TurnEvents))
    per = layout.perception_arrays(Perception.empty(b, n, torch.float64))
    st = layout.arena_arrays(s)
    cper.observe(
        0, st.x, st.y, st.heading, st.velocity, st.energy, st.alive, st.team, st.time, ev.scanned, ev.scan_bearing,
        ev.scan_distance, ev.bullet_victim, ev.bullet_owner, ev.bullet_damage, ev.message, np.zeros((b, n), bool),
        per.known, per.x, per.y, per.heading, per.velocity, per.energy, per.seen_time, per.last_damage,
        per.last_shooter, per.urgent_time, per.urgent_attacker, per.normal_time, per.named_target, per.named_time,
        True,
    )  # fmt: skip
    expected = layout.perception_arrays(p)
    for name in layout.PERCEPTION_FIELDS:
        np.testing.assert_array_equal(getattr(per, name), getattr(expected, name), err_msg=name)
    assert per.urgent_attacker[0, 0] == 6 and per.urgent_attacker[0, 2] == 6  # sender 1 beats sender 3
    assert per.urgent_attacker[0, 1] == 8  # robot 1 hears only sender 3
    assert per.named_target[0, 0, 3] == 7 and per.named_target[0, 5, 6] == 2


def test_message_codes_match_torch():
    ids = torch.arange(-1, 12)
    target, attacker = torch.meshgrid(ids, ids, indexing="ij")
    codes = comms.encode(target, attacker)
    got = np.array([[ccomms.encode(int(t), int(a)) for t, a in zip(tr, ar, strict=True)]
                    for tr, ar in zip(target, attacker, strict=True)])  # fmt: skip
    np.testing.assert_array_equal(got, codes.numpy())
    probe = torch.cat([codes.flatten(), torch.tensor([-5, 65535, 65536, 10**9])])
    for n in (5, 10):
        t_ref, a_ref = comms.decode(probe, n)
        got = np.array([ccomms.decode(int(c), n) for c in probe])
        np.testing.assert_array_equal(got[:, 0], t_ref.numpy())
        np.testing.assert_array_equal(got[:, 1], a_ref.numpy())


def test_hit_reductions_match_torch():
    """The largest damage and the last enemy slot per victim, as the torch scatters give them."""
    g = torch.Generator().manual_seed(3)
    b, n, k = 30, 10, 80
    ev = _events(b, n, k, g)
    team = np.repeat(np.array([[0] * 5 + [5] * 5]), b, axis=0)
    victim, owner, damage = (torch.from_numpy(a) for a in (ev.bullet_victim, ev.bullet_owner, ev.bullet_damage))
    tt = torch.from_numpy(team)
    old_damage = torch.rand(b, n, generator=g, dtype=torch.float64) * 3
    was_hit = hits.last_slot(victim, victim >= 0, n) >= 0
    expected_damage = torch.where(was_hit, hits.largest_damage(victim, damage, n), old_damage)
    enemy = torch.gather(tt, 1, owner) != torch.gather(tt, 1, victim.clamp(min=0))
    old_owner = torch.randint(-1, n, (b, n), generator=g)
    for min_damage in (-np.inf, 10.0):
        slot = hits.last_slot(victim, enemy & (damage >= min_damage), n)
        expected_owner = torch.where(slot >= 0, torch.gather(owner, 1, slot.clamp(min=0)), old_owner)
        got_damage, got_owner = old_damage.numpy().copy(), old_owner.numpy().copy()
        for bb in range(b):
            chits.largest_damage(bb, ev.bullet_victim, ev.bullet_damage, got_damage)
            chits.last_slot(bb, ev.bullet_victim, ev.bullet_owner, ev.bullet_damage, min_damage, team, got_owner)
        np.testing.assert_array_equal(got_damage, expected_damage.numpy())
        np.testing.assert_array_equal(got_owner, expected_owner.numpy())
    assert was_hit.any() and (~was_hit).any()
