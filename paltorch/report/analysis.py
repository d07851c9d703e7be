"""All the report's numbers, as one JSON-ready dict: the sweep, the case table, the six figure groups
(ANOVA and Welch tests on per-replication last-epoch ED) and the per-study trend tests."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np

from paltorch.report.curves import action_shares, case_epochs, case_summary, learning_curve, mean_se
from paltorch.report.errors import ReportWarning
from paltorch.report.load import Case
from paltorch.report.paper import (
    ALPHA,
    FIGURES,
    PERSONALITIES,
    ROLES,
    STUDY_NOTES,
    STUDY_OPPONENT,
    FigureSpec,
    table6_case,
)
from paltorch.report.stats import anova, paired, welch


def analyse(sweep_dir: Path, cases: list[Case], skipped: list[Path]) -> dict:
    """The report document (figures and findings are added by their own modules)."""
    members, duplicates = figure_members(cases)
    groups = {spec.key: group(sweep_dir, spec, members[spec.key]) for spec in FIGURES}
    trends = {}
    for study in STUDY_OPPONENT:
        specs = [spec for spec in FIGURES if spec.study == study]
        missing = sorted(m["table6_case"] for spec in specs for m in groups[spec.key]["missing"])
        trends[study] = trend(study, [c for spec in specs for c in members[spec.key].values()], missing)
    return {
        "sweep": sweep_info(sweep_dir, cases, skipped, duplicates),
        "alpha": ALPHA,
        "cases": [case_row(sweep_dir, case) for case in sorted(cases, key=_table_order)],
        "groups": groups,
        "trends": trends,
    }


def figure_members(cases: list[Case]) -> tuple[dict[str, dict[str, Case]], list[str]]:
    """fig key -> personality -> case (the first by path), and the duplicates left out."""
    members: dict[str, dict[str, Case]] = {spec.key: {} for spec in FIGURES}
    duplicates = []
    for case in cases:
        for spec in FIGURES:
            if (case.study, case.varied_role) != (spec.study, spec.role) or case.personality not in PERSONALITIES:
                continue
            held = members[spec.key].get(case.personality)
            if held is None:
                members[spec.key][case.personality] = case
            else:
                msg = f"case folder '{case.path}' repeats {spec.key} {case.personality} of '{held.path}'; left out"
                warnings.warn(msg, ReportWarning, stacklevel=2)
                duplicates.append(msg)
    return members, duplicates


def sweep_info(sweep_dir: Path, cases: list[Case], skipped: list[Path], duplicates: list[str]) -> dict:
    """What was read: the path (as given, so that a report names no folder of the machine that made it),
    the number of cases and the (usually single) P, Q and epoch length."""
    return {
        "path": str(sweep_dir),
        "n_cases": len(cases),
        "replications": sorted({c.replications for c in cases}),
        "rounds": sorted({c.rounds for c in cases}),
        "epoch_rounds": sorted({c.epoch_rounds for c in cases}),
        "learner": _distinct_learners(cases),
        "skipped": [str(p) for p in skipped],
        "duplicates": duplicates,
    }


def _distinct_learners(cases: list[Case]) -> list[dict]:
    """The distinct ``learner`` entries of the cases' case.json (lists, such as a network's hidden
    widths, compared as tuples), in a stable order."""
    frozen = lambda v: tuple(v) if isinstance(v, list) else v  # noqa: E731
    seen = {tuple(sorted((k, frozen(v)) for k, v in (c.meta.get("learner") or {}).items())): c for c in cases}
    return [dict(c.meta.get("learner") or {}) for _, c in sorted(seen.items(), key=lambda kv: repr(kv[0]))]


def case_row(sweep_dir: Path, case: Case) -> dict:
    """One row of the case table, with the team-0 learning curve."""
    curve = learning_curve(case)
    meta = {
        key: case.meta.get(key)
        for key in ("name", "table6_case", "opponent", "study", "commander", "driver", "gunner", "varied_role", "seed")
    }
    return meta | {
        "path": _rel(sweep_dir, case.path),
        "replications": case.replications,
        "rounds": case.rounds,
        "epoch_rounds": case.epoch_rounds,
        **case_summary(case),
        "learning": within_case_learning(case),
        "actions_last": {role: action_shares(case, role) for role in ROLES},
        "curve": {key: value.tolist() for key, value in curve.items()},
    }


def group(sweep_dir: Path, spec: FigureSpec, members: dict[str, Case]) -> dict:
    """One figure group: per-personality last-epoch ED per replication, the ANOVA and the Welch tests."""
    out = {"study": spec.study, "role": spec.role, "members": {}, "missing": []}
    opponent = STUDY_OPPONENT[spec.study]
    last = {}
    for personality in PERSONALITIES:
        case = members.get(personality)
        if case is None:
            out["missing"].append(
                {"personality": personality, "table6_case": table6_case(opponent, spec.role, personality)}
            )
            continue
        ep = case_epochs(case)
        values = ep[:, -1] if ep.shape[1] else np.zeros(0)
        mean, se = mean_se(values) if values.size else (np.nan, np.nan)
        last[personality] = values
        out["members"][personality] = {
            "case": case.name,
            "path": _rel(sweep_dir, case.path),
            "table6_case": case.meta["table6_case"],
            "n": int(values.size),
            "epochs": int(ep.shape[1]),
            "last_epoch": values.tolist(),
            "mean": _num(mean),
            "se": _num(se),
        }
    reason = group_reason(out)
    curves = [mean_se(case_epochs(members[p]))[0] for p in PERSONALITIES if p in members]  # [E] each
    out["magnitude"] = magnitude(spec.y_axis, curves)
    out["anova"] = _test(None if reason else anova([last[p] for p in PERSONALITIES]))
    out["welch_fn_ts"] = _pair("FN", "TS", last, reason)
    out["close_pairs"] = [_pair(a, b, last, reason) for a, b in spec.close_pairs]
    out["reason"] = reason or (None if out["anova"] else "no spread in the last-epoch values")
    return out


def magnitude(axis: tuple[float, float], curves: list[np.ndarray]) -> dict | None:
    """Where a figure's curves (epoch means over replications, energy/turn) lie against the paper's y
    axis: their range and the share of their points inside the axis range (None without points)."""
    values = np.concatenate([np.asarray(c, dtype=np.float64).ravel() for c in curves]) if curves else np.zeros(0)
    if values.size == 0 or not np.isfinite(values).all():
        return None
    lo, hi = axis
    inside = float(((values >= lo) & (values <= hi)).mean())
    return {"paper_axis": [lo, hi], "ours": [float(values.min()), float(values.max())], "inside": inside,
            "points": int(values.size)}  # fmt: skip


def group_reason(g: dict) -> str | None:
    """Why the group's tests cannot be computed, or None if they can."""
    if g["missing"]:
        return "cases missing: " + ", ".join(f"{m['personality']} (case {m['table6_case']})" for m in g["missing"])
    if any(m["epochs"] == 0 for m in g["members"].values()):
        return "a case has no whole epoch"
    n = min(m["n"] for m in g["members"].values())
    return f"too few replications (n = {n} < 2)" if n < 2 else None


def within_case_learning(case: Case) -> dict:
    """Did the case's team learn? Per replication, the mean team-0 ED of its last ``epoch_rounds``
    rounds minus that of its first ``epoch_rounds`` rounds (TensorBoard's ``ed/team``, rounds
    ``0 .. k - 1`` and ``Q - k .. Q - 1``), a paired t-test over replications (two-sided) with the
    95% interval of the difference; None where the rounds do not hold two windows."""
    k, q = case.epoch_rounds, case.rounds
    if q < 2 * k:
        return {"rounds": k, "first": None, "last": None, "test": None, "reason": f"fewer than {2 * k} rounds"}
    first = case.team_ed[:, :k, 0].mean(axis=1)  # [P]
    last = case.team_ed[:, q - k :, 0].mean(axis=1)
    test = _test(paired(last, first))
    return {"rounds": k, "first": float(first.mean()), "last": float(last.mean()), "test": test,
            "reason": None if test is not None else "too few replications or no spread"}  # fmt: skip


def trend(study: str, cases: list[Case], missing: list[int]) -> dict:
    """Paired t-test of last- vs first-epoch team-0 ED, pooled over the replications of the study's figure
    cases present (``missing``: the Table 6 numbers of those absent, recorded for the verdict)."""
    _, alternative = STUDY_NOTES[study]
    usable = [c for c in cases if c.rounds // c.epoch_rounds >= 2]
    out = {
        "alternative": alternative,
        "n_cases": len(cases),
        "missing_cases": missing,
        "n_cases_used": len(usable),
        "n_pairs": 0,
        "first_epoch_mean": None,
        "last_epoch_mean": None,
        "test": None,
        "reason": None,
    }
    if not cases:
        out["reason"] = f"no Study {study} figure cases in the sweep"
        return out
    if not usable:
        out["reason"] = "fewer than 2 epochs"
        return out
    first = np.concatenate([case_epochs(c)[:, 0] for c in usable])
    last = np.concatenate([case_epochs(c)[:, -1] for c in usable])
    out |= {"n_pairs": int(first.size), "first_epoch_mean": float(first.mean()), "last_epoch_mean": float(last.mean())}
    out["test"] = _test(paired(last, first, alternative))
    if out["test"] is None:
        out["reason"] = f"too few replications (n = {first.size} < 2)" if first.size < 2 else "no spread"
    return out


def _table_order(case: Case) -> tuple:
    """Table 6 cases first, in their order; then the rest by path."""
    number = case.meta["table6_case"]
    return (number is None, number or 0, str(case.path))


def _rel(sweep_dir: Path, path: Path) -> str:
    return str(path.relative_to(sweep_dir)) if path.is_relative_to(sweep_dir) else str(path)


def _pair(a: str, b: str, last: dict[str, np.ndarray], reason: str | None) -> dict:
    return {"a": a, "b": b, "test": _test(None if reason else welch(last[a], last[b]))}


def _test(result) -> dict | None:
    return None if result is None else {k: _num(v) for k, v in dataclasses.asdict(result).items()}


def _num(value):
    """JSON-safe: NaN and inf become None, numpy scalars become Python numbers."""
    if isinstance(value, str):
        return value
    value = value.item() if hasattr(value, "item") else value
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value
