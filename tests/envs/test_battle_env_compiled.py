"""``BattleEnv(backend="numba")``: the compiled engine behind the same TorchRL env (issue 12).

The env-level differential test copies a torch env's whole state (arena, PAL programs and their
perception, the MyFirstTeam programs, the round figures, who chooses) into the compiled engine
before every turn, plays that one turn in both with the same actions, and compares the outputs.
Where the two arenas resolve a turn differently (the compiled engine takes robots and bullets one
at a time, as Robocode does; the torch engine resolves simultaneous contacts together) the turn is
skipped: those differences belong to the arena's own tests. Everything else must agree exactly.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from paltorch.compiled import layout
from paltorch.compiled.engine import CompiledBattles
from paltorch.envs import BattleEnv
from paltorch.envs.battle_env import ROUND_FIGURES
from paltorch.robots.programs import NUM_ACTIONS, ROLES

FLOAT_TOLERANCE = 1e-9


@pytest.mark.parametrize("opponent", ["static", "learning"])
def test_check_env_specs(opponent):
    check_env_specs(BattleEnv(num_battles=3, opponent=opponent, backend="numba"))


def _compiled_copy(env: BattleEnv) -> CompiledBattles:
    """A compiled engine holding the torch env's whole state now."""
    c = CompiledBattles(env.state, env.pal, env.sample, env.scripted, env.tactics, env.max_round_turns)
    for name in ROUND_FIGURES:
        getattr(c.env, name)[...] = layout.numpy_of(env._round_stats[name])
    c.env.winner[...] = layout.numpy_of(env._winner)
    for i, role in enumerate(ROLES):
        c.env.choosing[i] = layout.numpy_of(env._choose[role])
    return c


def _close(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype == np.float64:
        with np.errstate(invalid="ignore"):  # inf - inf: equal infinities pass through a == b
            return bool(np.all((a == b) | (np.abs(a - b) <= FLOAT_TOLERANCE) | (np.isnan(a) & np.isnan(b))))
    return bool(np.array_equal(a, b))


def _arena_agrees(env: BattleEnv, c: CompiledBattles, b: int) -> bool:
    """Battle ``b``'s arena state and events after the turn are the same in both engines."""
    st, ev = layout.arena_arrays(env.state), layout.event_arrays(env.last_events)
    skip = {"bullet_hit_energy"}  # torch reports the energy after the whole bullet phase (spec §16)
    return all(_close(getattr(st, f)[b], getattr(c.st, f)[b]) for f in layout.ARENA_FIELDS) and all(
        _close(getattr(ev, f)[b], getattr(c.ev, f)[b]) for f in layout.EVENT_FIELDS if f not in skip
    )


@pytest.mark.slow  # 250 turns of the torch env against the compiled one (10 s)
def test_one_turn_from_the_same_state_gives_the_same_outputs():
    env = BattleEnv(num_battles=6, opponent=["static", "learning"] * 3, seed=5, backend="torch")
    g = torch.Generator().manual_seed(1)
    td = env.reset()
    compared = skipped = completions = 0
    for turn in range(250):
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)
        c = _compiled_copy(env)
        for i, role in enumerate(ROLES):
            c.env.actions[i] = td[role, "action"].reshape(6, 10).numpy()
        out = env.step(td)  # the turn; the reset of finished rounds comes after the comparison
        c.step()
        nxt = out["next"]
        for b in range(6):
            if not _arena_agrees(env, c, b):
                skipped += 1
                continue
            compared += 1
            for i, role in enumerate(ROLES):
                g_ = nxt[role][b]
                assert np.array_equal(g_["observation"].reshape(10).numpy(), c.rep.state_index[b]), (turn, b, role)
                assert np.array_equal(g_["mask"].reshape(10).numpy(), c.env.choosing[i, b]), (turn, b, role)
                assert np.array_equal(g_["completed"].reshape(10).numpy(), c.rep.completed[i, b]), (turn, b, role)
                assert np.array_equal(g_["terminal"].reshape(10).numpy(), c.rep.terminal[i, b]), (turn, b, role)
                assert np.array_equal(g_["running_action"].reshape(10).numpy(), c.pal.action[i, b]), (turn, b, role)
                reward = g_["reward"].reshape(10).numpy()
                assert _close(reward, c.rep.reward[i, b]), (turn, b, role, reward, c.rep.reward[i, b])
                completions += int(c.rep.completed[i, b].sum())
            for name in ROUND_FIGURES:
                assert _close(nxt["robots", name][b].reshape(10).numpy(), getattr(c.env, name)[b]), (turn, b, name)
            assert int(nxt["winner"][b]) == int(c.env.winner[b])
            assert bool(nxt["terminated"][b]) == bool(c.env.done[b])
            assert bool(nxt["truncated"][b]) == bool(c.env.truncated[b])
        td = env.maybe_reset(env._step_mdp(out))  # what step_and_maybe_reset does after the step
    assert compared > 0.8 * (compared + skipped), (compared, skipped)
    assert completions > 500 and int(env.state.round.max()) >= 0


def test_determinism_batch_and_thread_independence():
    """A battle alone equals the same battle in a batch, on 1 or 2 threads, bit for bit."""
    import numba

    def energies(ids: list[int], threads: int) -> torch.Tensor:
        old = numba.get_num_threads()
        numba.set_num_threads(threads)
        try:
            env = BattleEnv(num_battles=len(ids), opponent="learning", seed=11, battle_ids=ids, backend="numba")
            td = env.reset()
            out = []
            for t in range(300):
                for role in ROLES:
                    td[role, "action"] = torch.full(td[role, "mask"].shape, t % NUM_ACTIONS[role])
                o, td = env.step_and_maybe_reset(td)
                out.append(torch.cat([o["next", "robots", "energy"].flatten(1), env.state.x, env.state.y], 1))
            return torch.stack(out, 1)
        finally:
            numba.set_num_threads(old)

    batch = energies([0, 1, 2, 3], 2)
    assert torch.equal(batch, energies([0, 1, 2, 3], 2)), "determinism"
    assert torch.equal(batch, energies([0, 1, 2, 3], 1)), "thread count"
    assert torch.equal(batch[1:2], energies([1], 1)), "batch independence"
    assert not torch.equal(batch[0], batch[1])
