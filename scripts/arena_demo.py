"""A short arena demo: B battles of two five-robot teams under random commands, round after round.

    python scripts/arena_demo.py [--battles 25] [--rounds 1] [--seed 0]

Stands in for ``scripts/train.py`` until the training script exists. Prints, per round, the mean
decisive turn and the win split, then the speed.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena import Arena, ArenaConfig  # noqa: E402
from scripts.bench import random_commands  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--battles", type=int, default=25)
    p.add_argument("--rounds", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    if args.battles < 1 or args.rounds < 1:
        p.error("--battles and --rounds must be >= 1")
    arena = Arena(ArenaConfig(num_battles=args.battles, seed=args.seed))
    state = arena.reset()
    pool = random_commands(args.battles, 10, torch.Generator().manual_seed(args.seed), "cpu", arena.dtype)
    finished = torch.zeros(args.battles, dtype=torch.long)
    decided, winners = [], []
    turns, t0 = 0, time.perf_counter()
    while int(finished.min()) < args.rounds:
        state, ev = arena.step(state, pool[turns % len(pool)], validate=False)
        turns += 1
        counting = ev.round_decided & (finished < args.rounds)
        decided += state.decided_turn[counting].tolist()
        winners += ev.winner_team[counting].tolist()
        done = state.round_done
        finished += done.long()
        state = arena.next_round(state, done)
    elapsed = time.perf_counter() - t0
    wins = {team: sum(w == team for w in winners) for team in (0, 5, -1)}
    print(f"{args.battles} battles x {args.rounds} rounds of 5 v 5 under random commands")
    print(f"decisive turn: mean {sum(decided) / len(decided):.0f}, min {min(decided)}, max {max(decided)}")
    print(f"wins: team A {wins[0]}, team B {wins[5]}, draws {wins[-1]}")
    print(f"{turns} turns in {elapsed:.1f} s: {args.battles * turns / elapsed:,.0f} battle-turns/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
