"""The report of a sweep: Figures 4-9, the case table, the tests and a verdict per paper finding.

    from paltorch.report import make_report
    make_report("outputs/sweep")   # writes fig4.png ... fig9.png, report.md, report.json there

Reads every ``case.json`` + ``metrics.npz`` folder below the sweep (see ``load``); imports no hydra.
"""

from __future__ import annotations

import json
from pathlib import Path

from paltorch.report.analysis import analyse
from paltorch.report.errors import ReportError, ReportWarning
from paltorch.report.findings import findings
from paltorch.report.load import load_sweep
from paltorch.report.markdown import render

__all__ = ["ReportError", "ReportWarning", "make_report"]


def make_report(sweep_dir: str | Path, out_dir: str | Path | None = None) -> Path:
    """Writes the report of ``sweep_dir`` into ``out_dir`` (default ``sweep_dir``); returns report.md's path.

    Raises:
        ReportError: ``sweep_dir`` is not a folder, holds no complete case, or a case is malformed.
    """
    sweep_dir = Path(sweep_dir)
    cases, skipped = load_sweep(sweep_dir)
    out = Path(out_dir) if out_dir is not None else sweep_dir
    out.mkdir(parents=True, exist_ok=True)
    doc = analyse(sweep_dir, cases, skipped)
    # matplotlib is imported only once there is something to draw: a bad SWEEP_DIR then fails fast,
    # and its first-import font-cache message never mixes into the one-line error
    from paltorch.report.figures import draw_figures

    doc["figures"] = draw_figures(doc, out)
    doc["findings"] = findings(doc)
    (out / "report.json").write_text(json.dumps(doc, indent=1, allow_nan=False))
    path = out / "report.md"
    path.write_text(render(doc))
    return path
