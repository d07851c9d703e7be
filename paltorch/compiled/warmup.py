"""Compiles (or loads from numba's cache) every kernel of the compiled engine once.

    python -m paltorch.compiled.warmup                 # every kernel, one process
    python -m paltorch.compiled.warmup --part fused    # one part (fused, engine): run both at once on 2 cores

The first use of the compiled engine on a machine compiles its kernels, which takes minutes on
a 2-core CPU; ``cache=True`` then keeps the machine code next to the sources (``__pycache__``, or
``NUMBA_CACHE_DIR``), and later processes load it in seconds. This runs the env (both opponents,
a reset, turns and a partial reset), the fused training loop, the arena kernels and the
torch-state wrappers on tiny inputs, so that a test session, a sweep or a benchmark starts from a warm cache;
``--part match`` also the MyFirstTeam match kernel (``paltorch.compiled.match``: ``Match`` on numba and
``scripts/bench_robocode.py``, not training; it lowers the whole turn once more, about 140 s of CPU
here). It prints the seconds taken.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import torch

PARTS = ("fused", "engine")  # run in two processes at once, they compile on two cores (the test session does)
EXTRA_PARTS = ("env", "match")  # env: BattleEnv's reset and step only (a subset of engine; a training run's
# clip needs it); match: the MyFirstTeam match kernel (Match on numba, bench_robocode.py; the test session warms it)


def warm(parts: tuple[str, ...] = PARTS) -> float:
    """Runs every compiled kernel of ``parts`` once; returns the seconds it took.

    ``fused``: a reset env and the fused training loop; ``engine``: the arena kernels, then the env's
    step and partial reset (its reset kernel is usually in the cache by then, from ``fused``);
    ``env``: the env's step and partial reset alone; ``match``: the match kernel of ``Match.advance`` / ``play``."""
    t0 = time.perf_counter()
    for part in parts:
        if part not in PARTS + EXTRA_PARTS:
            raise ValueError(f"part must be one of {list(PARTS + EXTRA_PARTS)}, got {part!r}")
    if "fused" in parts:
        _warm_fused()
    if "engine" in parts:
        _warm_engine()
    elif "env" in parts:
        _warm_env()
    if "match" in parts:
        _warm_match()
    return time.perf_counter() - t0


def cold_kernels(loop: str) -> set[str]:
    """Which of a training run's kernels numba would compile now (no fresh entry in its cache):
    ``reset`` (the env's reset), ``loop`` (the fused loop, or the env's step for the TorchRL loop)
    and ``env`` (the env's step). Read from numba's cache index; empty when that cannot be read."""
    from paltorch.compiled import engine
    from paltorch.compiled import loop as fused

    kernels = {"reset": engine._reset_range, "env": engine._step_range}
    kernels["loop"] = fused._play_range if loop == "fused" else engine._step_range
    try:
        return {name for name, k in kernels.items() if not k.signatures and not k._cache._cache_file._load_index()}
    except Exception:  # noqa: BLE001  (numba's cache internals: no notice rather than a failed run)
        return set()


def _warm_fused() -> None:
    from paltorch.learning import build
    from paltorch.loops.fused_loop import FusedLoop
    from paltorch.metrics.rounds import RoundRecorder

    env, policy, learner = build(2, ["static", "learning"], backend="numba", max_round_turns=3)
    env.reset()
    FusedLoop(env, policy, learner, RoundRecorder(2, 2, 2, 5, torch.float64, "cpu")).play(4)


def _warm_engine() -> None:
    from paltorch.arena import Arena, ArenaConfig, Commands
    from paltorch.compiled import layout
    from paltorch.compiled.arena import make_scratch, start_round_state, start_rounds, step_battles, step_state

    state = Arena(ArenaConfig(num_battles=2)).reset()
    st, b, n, k = layout.arena_arrays(state), 2, state.num_robots, state.bullet_active.shape[1]
    step_battles(st, layout.command_arrays(Commands.idle(b, n)), layout.empty_events(b, n, k), make_scratch(b, n, k))
    start_rounds(st, np.ones(b, np.bool_), np.full((b, n, 3), np.nan), False)
    state, _ = step_state(state, Commands.idle(b, n))
    start_round_state(state, torch.tensor([True, False]))
    _warm_env()


def _warm_env() -> None:
    from paltorch.envs import BattleEnv
    from paltorch.robots.programs import ROLES

    env = BattleEnv(num_battles=2, opponent=["static", "learning"], backend="numba", max_round_turns=3)
    td = env.reset()
    for _ in range(4):  # the third turn truncates the round: a partial reset follows
        for role in ROLES:
            td[role, "action"] = torch.zeros_like(td[role, "mask"], dtype=torch.int64)
        _, td = env.step_and_maybe_reset(td)


def _warm_match() -> None:
    from paltorch.robots.match import Match

    Match("random", "sample_team", 2, robots_per_team=2, backend="numba").advance(3)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description="Compiles (or loads from numba's cache) the compiled engine's kernels.")
    p.add_argument(
        "--part",
        default=",".join(PARTS),
        help=f"comma list of {', '.join(PARTS + EXTRA_PARTS)} (default: {', '.join(PARTS)})",
    )
    parts = tuple(p.parse_args(argv).part.split(","))
    try:
        seconds = warm(parts)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"compiled engine ready in {seconds:.1f} s ({', '.join(parts)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
