"""Probe (a tool, not engine code): what one Python call of the compiled arena's per-turn kernel costs.

``bench.py --parts arena`` calls ``step_battles`` once per turn; at B = 1 the call itself (numba
unboxes the state, command, event and scratch arrays on every call) bounds the rate. This times the
call on an empty range of battles and the call that plays one turn, at B = 1 and B = 600, one thread.

    python scripts/probes/call_overhead.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))  # bench.random_commands


def main() -> int:
    import numba
    import torch
    from bench import random_commands

    from paltorch.arena import Arena, ArenaConfig
    from paltorch.compiled import layout
    from paltorch.compiled.arena import make_scratch, step_battles
    from paltorch.compiled.arena import step as compiled_step

    numba.set_num_threads(1)
    for b in (1, 600):
        state = Arena(ArenaConfig(num_battles=b, seed=1)).reset()
        st = layout.arena_arrays(state)
        n, k = state.num_robots, state.bullet_active.shape[1]
        ev, scratch = layout.empty_events(b, n, k), make_scratch(b, n, k)
        gen = torch.Generator().manual_seed(0)
        pool = [layout.command_arrays(c) for c in random_commands(b, n, gen, "cpu", torch.float64)]
        for i in range(50):  # warm-up (and the compile, if the cache is cold)
            step_battles(st, pool[i % len(pool)], ev, scratch)
        t0 = time.perf_counter()
        for i in range(200):
            step_battles(st, pool[i % len(pool)], ev, scratch)
        turn = (time.perf_counter() - t0) / 200
        t0 = time.perf_counter()
        for _ in range(2000):
            compiled_step._step_range(st, pool[0], ev, scratch, 0, 0)
        call = (time.perf_counter() - t0) / 2000
        print(f"B={b}: step_battles {turn * 1e6:.1f} us a call ({b / turn:,.0f} battle-turns/s); "
              f"the same kernel on no battle {call * 1e6:.1f} us")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
