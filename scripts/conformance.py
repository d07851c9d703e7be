"""Replays real-Robocode traces through the arena; exit status 0 only if no trace fails.

python scripts/conformance.py tests/data/robocode [--tolerance 1e-9] [--backend torch|numba]

Verdicts: PASS; ORDER (every disagreement lies within a moment whose outcome depends on Robocode's
random processing order, named in the report); FAIL. Exit status: 0 if no trace FAILs, 1 otherwise,
2 for bad arguments or trace files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.conformance import BACKENDS, format_reports, run_conformance  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", help="folder of trace files (*.json) or one trace file")
    parser.add_argument("--tolerance", type=float, default=1e-9, help="largest absolute error that passes")
    parser.add_argument("--backend", default="torch", help=f"arena engine: {' or '.join(BACKENDS)} (default torch)")
    args = parser.parse_args(argv)
    if args.backend not in BACKENDS:
        print(f"error: --backend must be one of {', '.join(BACKENDS)} (got {args.backend!r})", file=sys.stderr)
        return 2
    path = Path(args.dir)
    if path.is_dir():
        paths = sorted(path.glob("*.json"))
        if not paths:
            print(f"error: no *.json trace files in {str(path)!r}", file=sys.stderr)
            return 2
    else:
        paths = [path]
    try:
        reports = run_conformance(paths, args.tolerance, backend=args.backend)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(format_reports(reports, args.tolerance))
    verdicts = [r.verdict(args.tolerance) for r in reports]
    failed = verdicts.count("FAIL")
    print(
        f"\n{args.backend}: {verdicts.count('PASS')} passed, {verdicts.count('ORDER')} order-dependent, {failed} failed"
    )
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
