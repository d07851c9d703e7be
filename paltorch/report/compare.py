"""Two sweeps side by side: a main result and a variation of it (another Robocode naming rule, another
Eq. 3 reading, another [A] value), case by case and finding by finding.

    from paltorch.report.compare import compare_sweeps
    compare_sweeps("outputs/paper/seed0", "outputs/variation/seed0", labels=("paper", "variation"), out_dir="cmp")

Cases are matched by name (``static-C_FN-D_none-G_none``); for each pair the last-epoch team-0 ED of
both (mean and SE over replications), the difference (second minus first) and Welch's two-sided test
on the per-replication values. Each sweep's findings are computed as its own report computes them
(``analysis`` + ``findings``), and the verdicts are set side by side. Figures 4-9 are redrawn with both
sweeps' curves in one panel (first solid, second dashed).
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import numpy as np

from paltorch.report.analysis import _num, _table_order, _test, analyse
from paltorch.report.curves import case_epochs, case_summary
from paltorch.report.errors import ReportError, ReportWarning
from paltorch.report.findings import findings
from paltorch.report.fmt import p_value, pct, pm, signed
from paltorch.report.load import Case, load_sweep
from paltorch.report.paper import ALPHA, FIGURES, PERSONALITIES, STUDY_OPPONENT, FigureSpec
from paltorch.report.stats import welch


def compare_sweeps(
    first_dir: str | Path,
    second_dir: str | Path,
    labels: tuple[str, str],
    out_dir: str | Path,
    rounds: int | None = None,
) -> Path:
    """Writes ``comparison.md``, ``comparison.json`` and ``compare_figN.png`` into ``out_dir``; returns
    comparison.md's path. ``rounds``: compare only every case's first ``rounds`` rounds (a short
    variation against the same rounds of a long run; a battle's first rounds do not depend on how many
    follow).

    Raises:
        ReportError: a folder holds no complete case, the labels are not two distinct non-empty names,
            ``rounds`` is not in [1, a case's rounds], or the sweeps have no case in common.
    """
    labels = check_labels(labels)
    sweeps = [load_sweep(Path(d)) for d in (first_dir, second_dir)]
    if rounds is not None:
        sweeps = [([first_rounds(c, rounds) for c in cases], skipped) for cases, skipped in sweeps]
    by_name = [cases_by_name(cases) for cases, _ in sweeps]
    common = sorted((name for name in by_name[0] if name in by_name[1]), key=lambda n: _table_order(by_name[0][n]))
    if not common:
        raise ReportError(
            f"the sweeps '{first_dir}' and '{second_dir}' have no case in common "
            f"(first: {sorted(by_name[0])}; second: {sorted(by_name[1])})"
        )
    docs = []
    for d, (cases, skipped) in zip((first_dir, second_dir), sweeps, strict=True):
        doc = analyse(Path(d), cases, skipped)
        doc["findings"] = findings(doc)
        docs.append(doc)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = {
        "labels": list(labels),
        "rounds": rounds,
        "sweeps": [doc["sweep"] for doc in docs],
        "alpha": ALPHA,
        "cases": [case_pair(by_name[0][name], by_name[1][name]) for name in common],
        "only_first": sorted(set(by_name[0]) - set(common)),
        "only_second": sorted(set(by_name[1]) - set(common)),
        "findings": finding_pairs(docs[0]["findings"], docs[1]["findings"]),
    }
    result["figures"] = draw_comparisons(docs, labels, out)
    (out / "comparison.json").write_text(json.dumps(result, indent=1, allow_nan=False))
    path = out / "comparison.md"
    path.write_text(render(result))
    return path


def check_labels(labels) -> tuple[str, str]:
    """The two sweeps' names, as given; a clear error unless they are two distinct non-empty strings."""
    labels = tuple(str(x).strip() for x in labels)
    if len(labels) != 2 or not all(labels) or labels[0] == labels[1]:
        raise ReportError(f"labels must be two distinct non-empty names, got {list(labels)}")
    return labels


def first_rounds(case: Case, rounds: int) -> Case:
    """The case cut to its first ``rounds`` rounds (``[P, rounds]`` arrays; case.json's ``rounds`` too)."""
    if isinstance(rounds, bool) or not isinstance(rounds, int) or not 1 <= rounds <= case.rounds:
        raise ReportError(
            f"rounds must be an integer in [1, {case.rounds}] for case folder '{case.path}', got {rounds!r}"
        )
    return dataclasses.replace(
        case,
        meta=case.meta | {"rounds": rounds},
        team_ed=case.team_ed[:, :rounds],
        decided_turn=case.decided_turn[:, :rounds],
        winner=case.winner[:, :rounds],
        actions={role: counts[:, :rounds] for role, counts in case.actions.items()},
    )


def cases_by_name(cases: list[Case]) -> dict[str, Case]:
    """Case name -> case (the first by path; a repeated name is warned about and left out)."""
    out: dict[str, Case] = {}
    for case in cases:
        held = out.get(case.name)
        if held is not None:
            msg = f"case folder '{case.path}' repeats case '{case.name}' of '{held.path}'; left out"
            warnings.warn(msg, ReportWarning, stacklevel=2)
            continue
        out[case.name] = case
    return out


def last_epoch(case: Case) -> np.ndarray:
    """``[P]`` per-replication team-0 ED of the last whole epoch (empty without a whole epoch)."""
    ep = case_epochs(case)
    return ep[:, -1] if ep.shape[1] else np.zeros(0)


def case_pair(first: Case, second: Case) -> dict:
    """One row: both cases' last-epoch summaries, the difference (second - first) and Welch's test."""
    a, b = last_epoch(first), last_epoch(second)
    row = {"name": first.name, "table6_case": first.meta.get("table6_case"), "study": first.meta.get("study")}
    for key, case in (("first", first), ("second", second)):
        s = case_summary(case)
        row[key] = {
            "replications": case.replications,
            "rounds": case.rounds,
            "epochs": s["epochs"],
            "team_ed_last": s["team_ed_last"],
            "team_ed_last_se": s["team_ed_last_se"],
            "win_rate_last": s["win_rate_last"],
            "mean_round_length": s["mean_round_length"],
        }
    row["difference"] = _num(float(b.mean() - a.mean())) if a.size and b.size else None
    row["welch"] = _test(welch(b, a) if a.size and b.size else None)
    return row


def finding_pairs(first: list[dict], second: list[dict]) -> list[dict]:
    """Each finding's verdict in both sweeps (and, for figures, both magnitude verdicts)."""
    second_by_key = {f["key"]: f for f in second}
    out = []
    for f in first:
        g = second_by_key[f["key"]]
        row = {"key": f["key"], "finding": f["finding"], "verdicts": [f["verdict"], g["verdict"]]}
        if "magnitude" in f or "magnitude" in g:
            row["magnitude"] = [f.get("magnitude", {}).get("verdict"), g.get("magnitude", {}).get("verdict")]
        out.append(row)
    return out


def draw_comparisons(docs: list[dict], labels: tuple[str, str], out_dir: Path) -> dict[str, str | None]:
    """``compare_figN.png`` for each figure with cases in both sweeps; fig key -> file name or None."""
    written = {}
    for spec in FIGURES:
        groups = [doc["groups"][spec.key] for doc in docs]
        if not all(g["members"] for g in groups):
            written[spec.key] = None
            continue
        rows = [{row["path"]: row for row in doc["cases"]} for doc in docs]
        draw_comparison(spec, groups, rows, labels, out_dir / f"compare_{spec.key}.png")
        written[spec.key] = f"compare_{spec.key}.png"
    return written


def draw_comparison(spec: FigureSpec, groups: list[dict], rows: list[dict], labels, path: Path) -> None:
    """One figure: each personality's curve of the first sweep (solid) and the second (dashed), with SE bars."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from paltorch.report.figures import COLORS, MARKERS

    fig = Figure(figsize=(7.5, 4.8), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    for g, by_path, label, style in zip(groups, rows, labels, ("-", "--"), strict=True):
        for personality in PERSONALITIES:
            member = g["members"].get(personality)
            if member is None:
                continue
            curve = by_path[member["path"]]["curve"]
            x, mean, se = (np.asarray(curve[k], dtype=float) for k in ("x", "mean", "se"))
            if x.size == 0:
                continue
            ax.errorbar(x, mean, yerr=se, label=f"{personality}, {label}", color=COLORS[personality],
                        marker=MARKERS[personality], markersize=3, capsize=2, linewidth=1.1, linestyle=style)  # fmt: skip
    ax.axhspan(*spec.y_axis, color="0.92", zorder=0, label="the paper's y axis")
    ax.set_xlabel("Round")
    ax.set_ylabel("Mean energy derivative (energy/turn)")
    ax.set_title(f"Figure {spec.number}. Study {spec.study} ({STUDY_OPPONENT[spec.study]} opponent): {spec.role}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="best")
    fig.savefig(path)


def render(result: dict) -> str:
    """comparison.md."""
    a, b = result["labels"]
    lines = [
        f"# Comparison: {a} and {b}",
        "",
        f"- {a}: `{result['sweeps'][0]['path']}`",
        f"- {b}: `{result['sweeps'][1]['path']}`",
        "",
        *([f"Only the first {result['rounds']} rounds of every case are compared.", ""] if result["rounds"] else []),
        "Last-epoch team-0 ED (energy/turn), mean ± SE over replications; difference = "
        f"{b} - {a}; Welch's two-sided test on the per-replication values (alpha = {result['alpha']}).",
        "",
        f"| Case | Table 6 | {a} | {b} | difference | Welch t (df) | p | win rate {a} / {b} | round length {a} / {b} |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in result["cases"]:
        x, y, w = row["first"], row["second"], row["welch"]
        t = "n/a" if w is None else f"{w['t']:.2f} ({w['df']:.1f})"
        p = "n/a" if w is None else p_value(w["p_two_sided"])
        lines.append(
            f"| {row['name']} | {row['table6_case'] or '-'} | {pm(x['team_ed_last'], x['team_ed_last_se'])} | "
            f"{pm(y['team_ed_last'], y['team_ed_last_se'])} | {signed(row['difference'])} | {t} | {p} | "
            f"{pct(x['win_rate_last'])} / {pct(y['win_rate_last'])} | "
            f"{x['mean_round_length']:.1f} / {y['mean_round_length']:.1f} |"
        )
    for key, label in (("only_first", a), ("only_second", b)):
        if result[key]:
            lines += ["", f"Only in {label}: " + ", ".join(result[key]) + "."]
    lines += ["", "## Findings", "", f"| Finding | paper | {a} | {b} | magnitude {a} / {b} |", "|---|---|---|---|---|"]
    for f in result["findings"]:
        mag = " / ".join(v or "-" for v in f["magnitude"]) if "magnitude" in f else "-"
        lines.append(f"| {f['key']} | {f['finding']} | {f['verdicts'][0]} | {f['verdicts'][1]} | {mag} |")
    figures = [(key, name) for key, name in result["figures"].items() if name]
    if figures:
        lines += ["", "## Figures", "", f"Solid: {a}; dashed: {b}; grey band: the paper's y axis.", ""]
        lines += [f"![{key}]({name})" for key, name in figures]
    return "\n".join(lines) + "\n"
