"""Compiles (or loads from numba's cache) every kernel of the compiled engine once.

    python -m paltorch.compiled.warmup

The first use of the compiled engine on a machine compiles its kernels, which takes minutes on
a 2-core CPU; ``cache=True`` then keeps the machine code next to the sources (``__pycache__``, or
``NUMBA_CACHE_DIR``), and later processes load it in seconds. This runs the env (both opponents,
a reset, turns and a partial reset), the fused training loop, the arena kernels and the
torch-state wrappers on tiny inputs, so that a test session, a sweep or a benchmark starts from a warm cache. It prints the seconds taken.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import torch


def warm() -> float:
    """Runs every compiled kernel once; returns the seconds it took."""
    t0 = time.perf_counter()
    from paltorch.arena import Arena, ArenaConfig, Commands
    from paltorch.compiled import layout
    from paltorch.compiled.arena import make_scratch, start_round_state, start_rounds, step_battles, step_state
    from paltorch.envs import BattleEnv
    from paltorch.learning import build
    from paltorch.loops.fused_loop import FusedLoop
    from paltorch.metrics.rounds import RoundRecorder
    from paltorch.robots.programs import ROLES

    env = BattleEnv(num_battles=2, opponent=["static", "learning"], backend="numba", max_round_turns=3)
    td = env.reset()
    for _ in range(4):  # the third turn truncates the round: a partial reset follows
        for role in ROLES:
            td[role, "action"] = torch.zeros_like(td[role, "mask"], dtype=torch.int64)
        _, td = env.step_and_maybe_reset(td)
    env, policy, learner = build(2, ["static", "learning"], backend="numba", max_round_turns=3)
    env.reset()
    FusedLoop(env, policy, learner, RoundRecorder(2, 2, 2, 5, torch.float64, "cpu")).play(4)
    state = Arena(ArenaConfig(num_battles=2)).reset()
    st, b, n, k = layout.arena_arrays(state), 2, state.num_robots, state.bullet_active.shape[1]
    step_battles(st, layout.command_arrays(Commands.idle(b, n)), layout.empty_events(b, n, k), make_scratch(b, n, k))
    start_rounds(st, np.ones(b, np.bool_), np.full((b, n, 3), np.nan), False)
    state, _ = step_state(state, Commands.idle(b, n))
    start_round_state(state, torch.tensor([True, False]))
    return time.perf_counter() - t0


def main() -> int:
    print(f"compiled engine ready in {warm():.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
