"""The report of a sweep: Figures 4-9, the case table, the tests and a verdict per paper finding.

    from paltorch.report import make_report
    make_report("outputs/sweep")   # writes fig4.png ... fig9.png, report.md, report.json, epoch_curves.csv there

Reads every ``case.json`` + ``metrics.npz`` folder below the sweep (see ``load``); imports no hydra.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from paltorch.report.analysis import analyse
from paltorch.report.errors import ReportError, ReportWarning
from paltorch.report.factors import analyse_factors
from paltorch.report.findings import findings
from paltorch.report.load import load_sweep
from paltorch.report.markdown import render

__all__ = ["CURVE_COLUMNS", "ReportError", "ReportWarning", "make_report", "write_epoch_curves"]


def make_report(sweep_dir: str | Path, out_dir: str | Path | None = None, baseline: str | None = None) -> Path:
    """Writes the report of ``sweep_dir`` into ``out_dir`` (default ``sweep_dir``); returns report.md's path.

    Any cases: the case table, the epoch curves of every case (``curves.png``), a one-way ANOVA per
    factor the cases vary, and with ``baseline`` (a case's name or folder) Welch's t-test of every
    case against it. The paper's cases also get Figures 4-9 and a verdict per finding.

    Raises:
        ReportError: ``sweep_dir`` is not a folder, holds no complete case, a case is malformed, or
            ``baseline`` is not one of its cases.
    """
    sweep_dir = Path(sweep_dir)
    cases, skipped = load_sweep(sweep_dir)
    doc = analyse(sweep_dir, cases, skipped)
    doc["factors"] = analyse_factors(sweep_dir, cases, baseline)
    out = Path(out_dir) if out_dir is not None else sweep_dir
    out.mkdir(parents=True, exist_ok=True)
    # matplotlib is imported only once there is something to draw: a bad SWEEP_DIR then fails fast,
    # and its first-import font-cache message never mixes into the one-line error
    from paltorch.report.figures import draw_curves, draw_figures

    doc["figures"] = draw_figures(doc, out)
    doc["curves_figure"] = draw_curves(doc, out / "curves.png")
    doc["findings"] = findings(doc)
    (out / "report.json").write_text(json.dumps(doc, indent=1, allow_nan=False))
    write_epoch_curves(doc, out / "epoch_curves.csv")
    path = out / "report.md"
    path.write_text(render(doc))
    return path


CURVE_COLUMNS = ("case", "table6_case", "study", "opponent", "commander", "driver", "gunner", "replications",
                 "epoch", "round", "team_ed_mean", "team_ed_se")  # fmt: skip


def write_epoch_curves(doc: dict, path: Path) -> None:
    """Every case's learning curve as CSV, one row per whole epoch: the team-0 ED's mean and SE over
    replications at the epoch ending at ``round`` (the curves of the figures, without the raw metrics)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CURVE_COLUMNS)
        for c in doc["cases"]:
            head = [c["name"], c["table6_case"], c["study"], c["opponent"], c["commander"], c["driver"], c["gunner"],
                    c["replications"]]  # fmt: skip
            curve = zip(c["curve"]["x"], c["curve"]["mean"], c["curve"]["se"], strict=True)
            for e, (x, mean, se) in enumerate(curve, start=1):
                w.writerow([*head, e, x, repr(float(mean)), repr(float(se))])
