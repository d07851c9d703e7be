"""Writes report.md from the report document (analysis + figures + findings)."""

from __future__ import annotations

from paltorch.report.findings import DECISION_RULES
from paltorch.report.fmt import p_value, pct, plural, pm, signed, stat
from paltorch.report.paper import ACTIONS, FIGURES, PERSONALITIES, STUDY_OPPONENT, reward_factors
from paltorch.report.stats import holm


def render(doc: dict) -> str:
    """The whole report as Markdown: any cases' sections, then the paper's where it has Table 6 cases."""
    parts = [_header(doc), _case_table(doc), _learning(doc), _curves(doc), _factor_groups(doc), _baseline(doc)]
    if any(r["table6_case"] for r in doc["cases"]):
        parts += [_figures(doc), _groups(doc), _actions(doc), _trends(doc), _findings(doc)]
    return "\n\n".join(p for p in parts if p) + "\n"


def _curves(doc: dict) -> str:
    name = doc.get("curves_figure")
    if not name:
        return ""
    return "\n".join([
        "## Learning curves", "",
        f"Every case's team-0 ED per epoch (mean and s.e. over replications): `{name}`; the numbers are in "
        "`epoch_curves.csv`.", "", f"![Learning curves]({name})",
    ])  # fmt: skip


def _factor_groups(doc: dict) -> str:
    f = doc.get("factors")
    if not f or not f["groups"]:
        return ""
    lines = [
        "## One factor at a time",
        "",
        "Cases that differ in one factor only (every other factor held), on the per-replication mean team-0 ED of "
        "the last whole epoch: a one-way ANOVA across the factor's values. Factors that vary in this sweep: "
        + ", ".join(f"`{k}`" for k in f["varying"])
        + ".",
    ]
    for g in f["groups"]:
        held = ", ".join(f"{k}={v}" for k, v in g["held"].items() if k in _SHOWN_HELD) or "nothing else varies"
        lines += [
            "",
            f"### {g['factor']} ({held})",
            "",
            f"| {g['factor']} | Case | n | Last-epoch ED |",
            "|---|---|---:|---:|",
        ]
        for level in g["levels"]:
            mean = "-" if level["mean"] is None else signed(level["mean"])
            lines.append(f"| {level['value']} | {level['case']} | {level['n']} | {mean} |")
        a = g["anova"]
        lines.append("")
        lines.append(
            f"- One-way ANOVA: F({a['df_between']}, {a['df_within']}) = {stat(a['f'], '.3f')}, "
            f"p = {p_value(a['p'])}, eta^2 = {a['eta_squared']:.3f}"
            if a
            else "- One-way ANOVA: not computable (fewer than 2 replications with a whole epoch, or no spread)"
        )
    return "\n".join(lines)


_SHOWN_HELD = ("opponent", "commander", "driver", "gunner", "opponent.commander", "opponent.driver",
               "opponent.gunner", "tallies")  # fmt: skip


def _baseline(doc: dict) -> str:
    f = doc.get("factors")
    b = f and f["baseline"]
    if not b:
        return ""
    base = "-" if b["mean"] is None else signed(b["mean"])
    lines = [
        "## Against the baseline",
        "",
        f"Baseline: `{b['case']}` (`{b['path']}`), last-epoch ED {base}, n = {b['n']}. Welch's t-test of each case's "
        "per-replication last-epoch ED against it (t > 0: the case is higher), the 95% confidence interval of the "
        f"difference, and the p value Holm-adjusted for the {len(b['tests'])} comparisons.",
        "",
        "| Case | n | Last-epoch ED | Difference | 95% CI | t | df | p (two-sided) | p (Holm) | Cohen's d |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in b["tests"]:
        w, mean = r["welch"], "-" if r["mean"] is None else signed(r["mean"])
        if w is None:
            lines.append(f"| {r['case']} | {r['n']} | {mean} | - | - | - | - | not computable | - | - |")
        else:
            ci = f"{signed(w['ci_low'])} .. {signed(w['ci_high'])}"
            holm = "-" if r.get("p_holm") is None else p_value(r["p_holm"])
            lines.append(
                f"| {r['case']} | {r['n']} | {mean} | {signed(w['mean_difference'])} | {ci} | {stat(w['t'], '.3f')} "
                f"| {stat(w['df'], '.2f')} | {p_value(w['p_two_sided'])} | {holm} | {stat(w['cohen_d'], '.2f')} |"
            )
    return "\n".join(lines)


def _header(doc: dict) -> str:
    s = doc["sweep"]
    lines = [
        "# Sweep report",
        "",
        f"Sweep: `{s['path']}`, {s['n_cases']} cases; replications per case: {_set(s['replications'])}; "
        f"rounds per replication: {_set(s['rounds'])}; epoch: {_set(s['epoch_rounds'])} rounds (whole epochs only, "
        "the rest of the rounds dropped). ED = energy derivative (energy/turn) of team 0, the PAL team under test, "
        "unless marked opponent; ± is the standard error over replications.",
    ]
    learners = "; ".join(", ".join(f"{k} {v}" for k, v in learner.items()) for learner in s["learner"] if learner)
    if learners:
        lines[-1] += f" Learner: {learners}."
    for path in s["skipped"]:
        lines.append(f"- skipped incomplete case folder `{path}` (case.json without metrics.npz)")
    for msg in s["duplicates"]:
        lines.append(f"- {msg}")
    return "\n".join(lines)


def _case_table(doc: dict) -> str:
    lines = [
        "## Cases",
        "",
        "| Case | Table 6 | Opponent | Commander | Driver | Gunner | Reps | Team ED, last epoch "
        "| Opponent ED, last epoch | Win rate, last epoch | Mean round length (turns) |",
        "|---|---:|---|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in doc["cases"]:
        lines.append(
            f"| {r['name']} | {r['table6_case'] or '-'} | {r['opponent']} | {r['commander']} | {r['driver']} "
            f"| {r['gunner']} | {r['replications']} | {pm(r['team_ed_last'], r['team_ed_last_se'])} "
            f"| {pm(r['opponent_ed_last'], r['opponent_ed_last_se'])} | {pct(r['win_rate_last'])} "
            f"| {r['mean_round_length']:.1f} |"
        )
    return "\n".join(lines)


def _learning(doc: dict) -> str:
    rows = [r for r in doc["cases"] if r.get("learning")]
    if not rows:
        return ""
    k = rows[0]["learning"]["rounds"]
    adjusted = holm([None if r["learning"]["test"] is None else r["learning"]["test"]["p"] for r in rows])
    lines = [
        "## Learning within each case",
        "",
        f"Per replication, the mean team-0 ED of the last {k} rounds minus that of the first {k} (TensorBoard's "
        "`ed/team`): a paired t-test over replications, two-sided, with the 95% interval of the difference; "
        f"t is the difference in standard errors; p Holm-adjusted over the {plural(len(rows), 'case')}.",
        "",
        f"| Case | First {k} rounds | Last {k} rounds | Difference | 95% CI | t | p | p (Holm) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r, p_holm in zip(rows, adjusted, strict=True):
        g, t = r["learning"], r["learning"]["test"]
        if t is None:
            lines.append(f"| {r['name']} | - | - | - | - | - | {g['reason']} | - |")
            continue
        lines.append(
            f"| {r['name']} | {signed(g['first'])} | {signed(g['last'])} | {signed(t['mean_difference'])} "
            f"| {signed(t['ci_low'])} .. {signed(t['ci_high'])} | {stat(t['t'], '.2f')} | {p_value(t['p'])} "
            f"| {p_value(p_holm)} |"
        )
    return "\n".join(lines)


def _figures(doc: dict) -> str:
    lines = [
        "## Figures 4-9",
        "",
        "Every case's epoch curve (mean and s.e. over replications): `epoch_curves.csv`.",
        "",
    ]
    for spec in FIGURES:
        g, title = doc["groups"][spec.key], f"Figure {spec.number}: Study {spec.study}, {spec.role}"
        missing = ", ".join(
            f"case {m['table6_case']} ({STUDY_OPPONENT[spec.study]}, {spec.role} {m['personality']})"
            for m in g["missing"]
        )
        if doc["figures"][spec.key] is None:
            lines.append(f"- {title}: not drawn, its cases are missing from the sweep: {missing}.")
            continue
        lines.append(f"- {title}: `{doc['figures'][spec.key]}`" + (f"; missing: {missing}." if missing else ""))
    lines.append("")
    lines += [f"![Figure {spec.number}]({doc['figures'][spec.key]})" for spec in FIGURES if doc["figures"][spec.key]]
    return "\n".join(lines)


def _groups(doc: dict) -> str:
    lines = [
        "## Tests per study and role",
        "",
        "On the per-replication mean ED of the last whole epoch. Welch p is given two-sided and one-sided "
        "(H1: first > second).",
    ]
    for spec in FIGURES:
        g = doc["groups"][spec.key]
        lines += ["", f"### Figure {spec.number}: Study {spec.study} ({STUDY_OPPONENT[spec.study]}), {spec.role}", ""]
        lines += ["| Personality | Case | Table 6 | n | Last-epoch ED |", "|---|---|---:|---:|---:|"]
        absent = {m["personality"]: m["table6_case"] for m in g["missing"]}
        for p in PERSONALITIES:
            m = g["members"].get(p)
            lines.append(
                f"| {p} | {m['case']} | {m['table6_case'] or '-'} | {m['n']} | {pm(m['mean'], m['se'])} |"
                if m
                else f"| {p} | missing | {absent[p]} | 0 | - |"
            )
        lines.append("")
        a = g["anova"]
        lines.append(
            f"- One-way ANOVA: F({a['df_between']}, {a['df_within']}) = {stat(a['f'], '.3f')}, "
            f"p = {p_value(a['p'])}, eta^2 = {a['eta_squared']:.3f}"
            if a
            else f"- One-way ANOVA: not computable ({g['reason']})"
        )
        for pair in [g["welch_fn_ts"], *g["close_pairs"]]:
            lines.append(_welch_line(pair, g["reason"]))
    return "\n".join(lines)


def _welch_line(pair: dict, reason: str | None) -> str:
    t, name = pair["test"], f"Welch t-test {pair['a']} vs {pair['b']}"
    if t is None:
        return f"- {name}: not computable ({reason or 'no spread'})"
    return (
        f"- {name}: t = {t['t']:.3f}, df = {t['df']:.2f}, p = {p_value(t['p_two_sided'])} (two-sided), "
        f"{p_value(t['p_greater'])} (one-sided, {pair['a']} > {pair['b']}); mean difference "
        f"{signed(t['mean_difference'])}, Cohen's d = {t['cohen_d']:.2f}"
    )


ADJUSTMENT_MEANING = {  # what a factor > 1 does to an action's rewards, per learner.reward_adjustment
    "scale": "scales its gains and its losses up (learner.reward_adjustment=scale, the paper's Eq. 3)",
    "gains": "scales its gains up and leaves its losses as they are (learner.reward_adjustment=gains)",
    "bonus": "scales its gains up and its losses down (learner.reward_adjustment=bonus)",
}


def adjustment_sentence(doc: dict) -> str:
    """What the sweep's Eq. 3 reading does with a factor > 1 (runs from before the key used scale)."""
    used = sorted({learner.get("reward_adjustment", "scale") for learner in doc["sweep"]["learner"]})
    return "; or ".join(
        ADJUSTMENT_MEANING.get(name, f"is applied as learner.reward_adjustment={name}") for name in used
    )


def _actions(doc: dict) -> str:
    """Per figure: the share of each action of the varied role in the last epoch, with its Eq. 3 factor."""
    lines = [
        "## Actions of the varied role in the last epoch",
        "",
        "Share of each action among team 0's choices in the last whole epoch (all replications and robots), "
        "with the personality's Eq. 3 factor 1 + A . tally of that action (x1: no preference). A factor > 1 "
        + adjustment_sentence(doc)
        + ".",
    ]
    rows = {r["path"]: r for r in doc["cases"]}
    for spec in FIGURES:
        g = doc["groups"][spec.key]
        members = g["members"]
        shown = [(p, rows[members[p]["path"]]["actions_last"][spec.role]) for p in PERSONALITIES if p in members]
        if not any(shares for _, shares in shown):
            continue
        lines += ["", f"### Figure {spec.number}: Study {spec.study} ({STUDY_OPPONENT[spec.study]}), {spec.role}", ""]
        lines += [
            "| Personality | " + " | ".join(ACTIONS[spec.role]) + " |",
            "|---|" + "---:|" * len(ACTIONS[spec.role]),
        ]
        for p, shares in shown:
            cells = (
                [f"{x:.3f} (x{f})" for x, f in zip(shares, reward_factors(spec.role, p), strict=True)]
                if shares
                else ["-"] * len(ACTIONS[spec.role])
            )
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _trends(doc: dict) -> str:
    lines = ["## Trends over the battle (study notes)", ""]
    for study, tr in doc["trends"].items():
        t = tr["test"]
        if t is None:
            lines.append(f"- Study {study}: not computable ({tr['reason']})")
            continue
        lines.append(
            f"- Study {study}: first-epoch ED {signed(tr['first_epoch_mean'])}, last-epoch "
            f"{signed(tr['last_epoch_mean'])}, change {signed(t['mean_difference'])}; paired t-test "
            f"(one-sided, {tr['alternative']}) t({t['df']}) = {t['t']:.3f}, p = {p_value(t['p'])}, "
            f"{t['n']} replications from {plural(tr['n_cases_used'], 'case')}"
            + (f"; cases missing: {', '.join(map(str, tr['missing_cases']))}" if tr["missing_cases"] else "")
        )
    return "\n".join(lines)


def _findings(doc: dict) -> str:
    lines = ["## Findings", "", "Decision rules:", ""]
    lines += [f"- {rule}" for rule in DECISION_RULES]
    lines.append("")
    lines += [f"- **{f['key']}: {f['verdict']}.** {f['sentence']}" for f in doc["findings"]]
    return "\n".join(lines)


def _set(values: list) -> str:
    return ", ".join(str(v) for v in values) if values else "-"
