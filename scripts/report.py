"""The report of a sweep: Figures 4-9, a case table, ANOVA / Welch tests and a verdict per paper finding.

    python scripts/report.py SWEEP_DIR [--out DIR]

Reads every case folder (case.json + metrics.npz) below SWEEP_DIR and writes fig4.png ... fig9.png,
report.md, report.json and epoch_curves.csv into --out (default SWEEP_DIR). Bad input: one line on
stderr, exit 2.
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
    args = p.parse_args(argv)
    warnings.showwarning = _warn_line
    try:
        path = make_report(args.sweep_dir, args.out)
    except ReportError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
