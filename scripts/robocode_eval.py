"""A run's learned PAL team, played greedily in real Robocode 1.9.3.9 and in paltorch, compared.

    python scripts/robocode_eval.py RUN_DIR --rounds 300
    python scripts/robocode_eval.py RUN_DIR --rounds 300 --replication 3 --battles 25 --json > eval.json

The run's tables (``--replication``, ``--case`` for a run of several) are exported as a team jar
(``scripts/export_robocode.py``, greedy: epsilon 0, no learning) and play ``--rounds`` rounds headless
against the case's opponent (MyFirstTeam, or in Study II a second copy of the team playing the case's
opponent tables), in ``--jobs`` JVMs at once. paltorch plays the same tables greedily in ``--battles``
battles on the compiled engine, at least as many rounds. Per round: the team ED of both teams, the
decided turn and the winner, compared with the Kolmogorov-Smirnov test and Welch's t-test (Fisher's
exact test for the win rate) at 1 % (``paltorch.robocode.compare``). Exit status 0 when the PAL team's
ED passes both, 1 when it does not. ``--json`` prints one object: ``real`` and ``paltorch`` with the
per-round lists (``team_ed``, ``opponent_ed``, ``decided_turn``, ``winner``: 0 the PAL team, 1 its
opponent, -1 a draw), Robocode's skipped turns and the robots' error lines, and ``tests``.
Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.config import ConfigError  # noqa: E402
from paltorch.robocode.battle import RobocodeBattleError  # noqa: E402
from paltorch.robocode.compare import format_tests, robocode_health  # noqa: E402
from paltorch.robocode.export import ExportError, read_case  # noqa: E402
from paltorch.robocode.tools import RobocodeMissing, find_tools  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", type=Path, help="a finished scripts/train.py run (or a case folder of one)")
    p.add_argument("--rounds", type=int, required=True, help="real Robocode rounds (the issue asks >= 300)")
    p.add_argument("--replication", type=int, default=0, help="which replication's tables (default 0)")
    p.add_argument("--case", default=None, help="the case of a run with several")
    p.add_argument("--battles", type=int, default=25, help="paltorch battles B (default 25)")
    p.add_argument("--jobs", type=int, default=2, help="real Robocode JVMs at once (default 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of both systems' random numbers")
    p.add_argument("--plot", type=Path, default=None, help="also draw the comparison into this PNG")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)
    for key in ("rounds", "battles", "jobs"):
        if getattr(args, key) < 1:
            print(f"robocode_eval.py: --{key} must be >= 1, got {getattr(args, key)}", file=sys.stderr)
            return 2
    try:
        ct = read_case(args.run_dir, args.replication, args.case)
        find_tools()
        from paltorch.robocode.evaluate import evaluate
        from paltorch.robocode.paltorch_side import run_config

        out = evaluate(ct, run_config(ct.case_dir), args.rounds, args.battles, args.seed, args.jobs)
    except (ExportError, RobocodeMissing, ConfigError, RobocodeBattleError) as exc:
        print(f"robocode_eval.py: {exc}", file=sys.stderr)
        return 2
    if args.plot is not None:
        from paltorch.robocode.figures import ed_distributions

        ed_distributions(out, args.plot)
    if args.json:
        print(json.dumps(out))
    else:
        real, pal = out["real"], out["paltorch"]
        print(f"{out['case']}, replication {out['replication']}: {len(real['team_ed'])} real rounds "
              f"({real['seconds']:.0f} s), {len(pal['team_ed'])} paltorch rounds ({pal['seconds']:.1f} s)")  # fmt: skip
        print(format_tests(out["tests"]))
        print(robocode_health(real, left_out=True))
    return 0 if out["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
