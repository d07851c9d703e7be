"""The report of any cases: the factors they vary, a one-way ANOVA per factor, Welch against a baseline.

A case's **factors** are what its ``case.json`` says it is: the opponent, each role's personality
label of both teams, the information model, and every learner, tactics and arena value and the
seed. Only the factors that differ between the loaded cases are reported. For each such factor,
the cases that agree on every other factor form a group; a group of two or more cases gets a
one-way ANOVA on the per-replication last-epoch team-0 ED (the effect of that one factor with the
rest held). ``baseline``: Welch's t-test of every other case against the named case.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from paltorch.report.analysis import _test
from paltorch.report.curves import case_epochs
from paltorch.report.errors import ReportError
from paltorch.report.load import Case
from paltorch.report.paper import ROLES
from paltorch.report.stats import anova, holm, welch

SETTING_GROUPS = ("learner", "tactics", "arena")  # case.json objects whose values are factors


def case_factors(case: Case) -> dict[str, str]:
    """factor -> value (as text) of one case."""
    m = case.meta
    opponent_roles = m.get("opponent_personalities") or {}
    out = {"opponent": str(m["opponent"])}
    out.update({role: str(m[role]) for role in ROLES})
    out.update({f"opponent.{role}": str(opponent_roles.get(role, "none")) for role in ROLES})
    out["tallies"] = m.get("tallies_name") or ("paper" if "tallies" not in m else json.dumps(m["tallies"]))
    for group in SETTING_GROUPS:
        for key, value in sorted((m.get(group) or {}).items()):
            out[f"{group}.{key}"] = json.dumps(value)
    out["seed"] = str(m.get("seed"))
    return out


def varying_factors(cases: list[Case]) -> list[str]:
    """The factors whose value differs between ``cases``, in a stable order."""
    table = [case_factors(c) for c in cases]
    keys = list(dict.fromkeys(k for row in table for k in row))
    return [k for k in keys if len({row.get(k) for row in table}) > 1]


def last_epoch(case: Case) -> np.ndarray:
    """``[P]`` per-replication team-0 ED of the last whole epoch (empty without one)."""
    ep = case_epochs(case)
    return ep[:, -1] if ep.shape[1] else np.zeros(0)


def one_factor_groups(cases: list[Case], rel) -> list[dict]:
    """Per varying factor, the groups of cases that differ in it alone, each with its ANOVA."""
    factors = varying_factors(cases)
    table = [case_factors(c) for c in cases]
    out = []
    for factor in factors:
        rest = [k for k in factors if k != factor]
        groups: dict[tuple, dict[str, Case]] = {}
        for case, row in zip(cases, table, strict=True):
            members = groups.setdefault(tuple(row.get(k) for k in rest), {})
            members.setdefault(row.get(factor), case)
        for key, members in groups.items():
            if len(members) < 2:
                continue
            values = {level: last_epoch(c) for level, c in members.items()}
            test = anova(list(values.values())) if all(v.size >= 2 for v in values.values()) else None
            out.append({
                "factor": factor,
                "held": {k: v for k, v in zip(rest, key, strict=True)},
                "levels": [
                    {"value": level, "case": c.name, "path": rel(c.path), "n": int(values[level].size),
                     "mean": _mean(values[level])}
                    for level, c in members.items()
                ],
                "anova": _test(test),
            })  # fmt: skip
    return out


def find_baseline(cases: list[Case], baseline: str, rel) -> Case:
    """The case named ``baseline`` (its name, or its folder relative to the sweep)."""
    by_path = [c for c in cases if rel(c.path) == baseline or str(c.path) == baseline]
    if by_path:
        return by_path[0]
    by_name = [c for c in cases if c.name == baseline]
    if len(by_name) == 1:
        return by_name[0]
    if len(by_name) > 1:
        raise ReportError(
            f"--baseline {baseline!r} names {len(by_name)} case folders; give one by its folder: "
            + ", ".join(rel(c.path) for c in by_name)
        )
    names = ", ".join(sorted({c.name for c in cases}))
    raise ReportError(f"--baseline {baseline!r} is not a case of the sweep; its cases: {names}")


def against_baseline(cases: list[Case], base: Case, rel) -> dict:
    """Welch's t-test of every other case's last-epoch ED against the baseline's, the p values
    Holm-adjusted over these comparisons (``p_holm``)."""
    b = last_epoch(base)
    rows = []
    for case in cases:
        if case is base:
            continue
        a = last_epoch(case)
        test = welch(a, b) if a.size >= 2 and b.size >= 2 else None
        rows.append({"case": case.name, "path": rel(case.path), "n": int(a.size), "mean": _mean(a),
                     "welch": _test(test)})  # fmt: skip
    adjusted = holm([None if r["welch"] is None else r["welch"]["p_two_sided"] for r in rows])
    for row, p in zip(rows, adjusted, strict=True):
        row["p_holm"] = p  # Holm-adjusted two-sided p over the family of the comparisons against the baseline
    return {"case": base.name, "path": rel(base.path), "n": int(b.size), "mean": _mean(b), "tests": rows}


def analyse_factors(sweep_dir: Path, cases: list[Case], baseline: str | None) -> dict:
    """The report document's ``factors`` part (see the module docstring)."""

    def rel(path: Path) -> str:
        return str(path.relative_to(sweep_dir)) if path.is_relative_to(sweep_dir) else str(path)

    base = find_baseline(cases, baseline, rel) if baseline is not None else None
    return {
        "varying": varying_factors(cases),
        "groups": one_factor_groups(cases, rel),
        "baseline": None if base is None else against_baseline(cases, base, rel),
    }


def _mean(values: np.ndarray) -> float | None:
    return float(values.mean()) if values.size else None
