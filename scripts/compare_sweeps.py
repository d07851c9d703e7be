"""Two sweeps side by side (a main result and a variation): case table, verdicts per finding, Figures 4-9.

    python scripts/compare_sweeps.py FIRST_DIR SECOND_DIR [--labels FIRST,SECOND] [--rounds R] [--out DIR]

Reads every case folder (case.json + metrics.npz) below each folder, matches cases by name and writes
comparison.md, comparison.json and compare_fig4.png ... compare_fig9.png into --out (default
SECOND_DIR). --rounds R compares only every case's first R rounds (a short variation against the
same rounds of a long run). Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.report import ReportError  # noqa: E402
from paltorch.report.compare import compare_sweeps  # noqa: E402
from scripts.report import _warn_line  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("first", metavar="FIRST_DIR", help="the main result's sweep folder (searched recursively)")
    p.add_argument("second", metavar="SECOND_DIR", help="the variation's sweep folder")
    p.add_argument("--labels", default="first,second", help="the two sweeps' names, comma-separated")
    p.add_argument("--rounds", type=int, default=None, help="compare only every case's first R rounds")
    p.add_argument("--out", default=None, help="output folder (default SECOND_DIR)")
    args = p.parse_args(argv)
    warnings.showwarning = _warn_line
    try:
        path = compare_sweeps(
            args.first, args.second, tuple(args.labels.split(",")), args.out or args.second, args.rounds
        )
    except ReportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
