"""Export a run's PAL team as a Robocode 1.9.3.9 team jar.

    python scripts/export_robocode.py RUN_DIR --out pal_team.jar                 # greedy, replication 0
    python scripts/export_robocode.py RUN_DIR --replication 3 --learn --out pal_learning.jar
    python scripts/export_robocode.py outputs/paper --case static-C_FN-D_none-G_none --out fn.jar

Copy the jar into Robocode's ``robots/`` folder; the team appears in the New Battle dialog as
``paltorch.PalTeam <version>`` (docs/robocode.md). Greedy by default (epsilon 0, no learning);
``--learn`` keeps the case's epsilon and learns, writing the tables to the robot's data folder at
the battle's end. Needs a JDK and Robocode's jar (``apt-get install robocode default-jdk-headless``).
Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.robocode.export import ExportError, export_team  # noqa: E402
from paltorch.robocode.tools import RobocodeMissing  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir", type=Path, help="a finished scripts/train.py run (or a case folder of one)")
    p.add_argument("--out", type=Path, required=True, help="the team jar to write")
    p.add_argument("--replication", type=int, default=0, help="which replication's tables (default 0)")
    p.add_argument("--case", default=None, help="the case of a run with several")
    p.add_argument("--learn", action="store_true", help="keep learning in Robocode (default: greedy)")
    p.add_argument("--seed", type=int, default=0, help="seed of the Java robots' random numbers")
    args = p.parse_args(argv)
    try:
        info = export_team(args.run_dir, args.out, args.replication, args.learn, args.case, args.seed)
    except (ExportError, RobocodeMissing, RuntimeError) as exc:
        print(f"export_robocode.py: {exc}", file=sys.stderr)
        return 2
    mode = "learning" if info.learn else "greedy"
    print(f"wrote {info.jar}: team {info.team!r} ({info.case}, replication {info.replication}, {mode}; "
          f"data {info.data_bytes:,} of Robocode's 200,000 bytes)")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
