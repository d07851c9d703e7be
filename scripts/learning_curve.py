"""Learning curve of a PAL team against an opponent: team ED per round, mean over the battles.

    python scripts/learning_curve.py --battles 25 --rounds 200 --alpha 0.1 --out curve.json

Writes per-round means over battles of team 0's and team 1's energy derivative, the win rate,
and the mean of each block of ``--block`` rounds, as JSON (and prints the block means).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena.config import BACKENDS  # noqa: E402
from paltorch.compiled.threads import set_threads  # noqa: E402
from paltorch.loops import LOOPS  # noqa: E402
from paltorch.metrics.energy_derivative import mean_and_standard_error  # noqa: E402
from paltorch.training import build, learn  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--battles", type=int, default=25)
    p.add_argument("--rounds", type=int, default=200)
    p.add_argument("--opponent", default="static", choices=("static", "learning"))
    p.add_argument("--alpha", type=float, default=0.1)
    p.add_argument("--gamma", type=float, default=0.9)
    p.add_argument("--epsilon", type=float, default=0.1)
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--block", type=int, default=25, help="rounds per block mean")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--backend", default="numba", choices=BACKENDS, help="the engine (default: numba)")
    p.add_argument("--loop", default=None, choices=LOOPS, help="training loop (default: fused on numba)")
    p.add_argument("--out", default="")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    set_threads(args.threads)
    env, policy, learner = build(
        args.battles,
        args.opponent,
        alpha=args.alpha,
        gamma=args.gamma,
        epsilon=args.epsilon,
        seed=args.seed,
        backend=args.backend,
    )
    t0 = time.perf_counter()
    res = learn(env, policy, learner, args.rounds, loop=args.loop)
    wall = time.perf_counter() - t0
    ed = res.team_ed  # [B, rounds, T]
    k = args.rounds // args.block
    blocks = ed[:, : k * args.block].reshape(args.battles, k, args.block, 2).mean(2)  # [B, k, T]
    block_mean, block_se = mean_and_standard_error(blocks[..., 0])
    doc = {
        "args": vars(args), "wall_s": wall, "battle_turns": res.turns, "battle_turns_per_s": res.turns / wall,
        "team_ed_per_round": ed[..., 0].mean(0).tolist(), "opponent_ed_per_round": ed[..., 1].mean(0).tolist(),
        "win_rate_per_round": (res.winner == 1).to(torch.float64).mean(0).tolist(),
        "block_rounds": args.block, "team_ed_block_mean": block_mean.tolist(), "team_ed_block_se": block_se.tolist(),
        "mean_decided_turn": res.decided_turn.to(torch.float64).mean().item(),
    }  # fmt: skip
    for i, (m, se) in enumerate(zip(block_mean.tolist(), block_se.tolist(), strict=True)):
        print(f"rounds {i * args.block:4d}-{(i + 1) * args.block - 1:4d}: team ED {m:+.4f} +- {se:.4f}")
    print(f"{res.turns:,} battle-turns in {wall:.0f} s")
    if args.out:
        Path(args.out).write_text(json.dumps(doc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
