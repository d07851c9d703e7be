"""Replays real-Robocode traces through the batched arena; exit status 0 only if all pass.

python scripts/conformance.py tests/data/robocode [--tolerance 1e-9]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.conformance import format_reports, run_conformance  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="folder of trace files (*.json) or one trace file")
    parser.add_argument("--tolerance", type=float, default=1e-9, help="largest absolute error that passes")
    args = parser.parse_args(argv)
    path = Path(args.dir)
    if path.is_dir():
        paths = sorted(path.glob("*.json"))
        if not paths:
            print(f"error: no *.json trace files in {str(path)!r}", file=sys.stderr)
            return 2
    else:
        paths = [path]
    try:
        reports = run_conformance(paths, args.tolerance)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(format_reports(reports, args.tolerance))
    passed = sum(r.passed(args.tolerance) for r in reports)
    print(f"\n{passed} passed, {len(reports) - passed} failed")
    return 0 if passed == len(reports) else 1


if __name__ == "__main__":
    sys.exit(main())
