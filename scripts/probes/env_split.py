"""Probe (a tool, not engine code): where a TorchRL env step's time goes at B = 600, 2 threads.

Times ``BattleEnv.step_and_maybe_reset`` (random actions against the static opponent) and the compiled
kernel of that step alone (``CompiledBattles.step``, ``full=True``) alternately in one process, 20 steps
per sample, medians of 7; the difference is the actions, TorchRL's step, the TensorDict output,
``step_mdp`` and the resets (``docs/performance.md``, section 7).

    python scripts/probes/env_split.py
"""

from __future__ import annotations

import statistics
import time

import torch

from paltorch.compiled.threads import set_threads
from paltorch.envs import BattleEnv
from paltorch.robots.programs import NUM_ACTIONS, ROLES

B, THREADS, STEPS, SAMPLES, WARMUP = 600, 2, 20, 7, 60


def main() -> None:
    set_threads(THREADS)
    env = BattleEnv(num_battles=B, opponent="static", seed=3, backend="numba")
    g = torch.Generator().manual_seed(0)
    td = env.reset()

    def choose(td) -> None:
        for role in ROLES:
            td[role, "action"] = torch.randint(NUM_ACTIONS[role], td[role, "mask"].shape, generator=g)

    for _ in range(WARMUP):
        choose(td)
        _, td = env.step_and_maybe_reset(td)
    whole, kernel = [], []
    for _ in range(SAMPLES):
        t0 = time.perf_counter()
        for _ in range(STEPS):
            choose(td)
            _, td = env.step_and_maybe_reset(td)
        whole.append((time.perf_counter() - t0) / STEPS)
        t0 = time.perf_counter()
        for _ in range(STEPS):
            env._compiled.step()
        kernel.append((time.perf_counter() - t0) / STEPS)
    w, k = statistics.median(whole), statistics.median(kernel)
    print(f"B = {B}, {THREADS} threads: env step {w * 1e3:.2f} ms ({B / w:,.0f} battle-turns/s), kernel alone "
          f"{k * 1e3:.2f} ms ({B / k:,.0f}/s), the rest (actions, TorchRL step, TensorDict output, step_mdp, "
          f"resets) {(w - k) * 1e3:.2f} ms")  # fmt: skip


if __name__ == "__main__":
    main()
