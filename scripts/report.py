"""The report of a run of any cases: the case table, the curves, ANOVA per factor, Welch against a baseline;
for the paper's cases also Figures 4-9 and a verdict per paper finding.

    python scripts/report.py SWEEP_DIR [--out DIR] [--baseline CASE]

Reads every case folder (case.json + metrics.npz) below SWEEP_DIR and writes report.md, report.json,
epoch_curves.csv, curves.png (and fig4.png ... fig9.png for the paper's cases) into --out (default
SWEEP_DIR). --baseline: a case's name (or its folder below SWEEP_DIR) that every other case is
tested against (Welch). Bad input: one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.report import ReportError, ReportWarning, make_report  # noqa: E402


def _warn_line(message, category, filename, lineno, file=None, line=None) -> None:
    """Report warnings as one ``warning: ...`` line; others as Python prints them."""
    if issubclass(category, ReportWarning):
        print(f"warning: {message}", file=sys.stderr)
    else:
        print(warnings.formatwarning(message, category, filename, lineno, line), file=sys.stderr, end="")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sweep_dir", metavar="SWEEP_DIR", help="folder holding the case folders (searched recursively)")
    p.add_argument("--out", default=None, help="output folder (default SWEEP_DIR)")
    p.add_argument("--baseline", default=None, help="a case name (or folder) to test every other case against")
    args = p.parse_args(argv)
    warnings.showwarning = _warn_line
    try:
        path = make_report(args.sweep_dir, args.out, args.baseline)
    except ReportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
