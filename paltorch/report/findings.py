"""One verdict and one sentence per paper finding (Figures 4-9 and the two study notes).

Verdicts are "supports", "does not support" or "cannot tell"; DECISION_RULES states how each is reached.
"""

from __future__ import annotations

from paltorch.report.fmt import p_value, plural, signed, stat
from paltorch.report.paper import ALPHA, FIGURES, PERSONALITIES, STUDY_NOTES, FigureSpec

SUPPORTS, NOT_SUPPORTS, CANNOT_TELL = "supports", "does not support", "cannot tell"

DECISION_RULES = (
    f"Every test uses alpha = {ALPHA} on the per-replication mean team-0 ED of the last whole epoch "
    "(one value per replication and case).",
    f'"No difference between personalities" is supported when the one-way ANOVA across TS, TN, FS, FN gives '
    f"p >= {ALPHA}, and not supported when p < {ALPHA}. A p >= {ALPHA} means no difference was detected; with few "
    "replications that is weak evidence that there is none.",
    '"FN best, TS worst" (the main claim of Figures 6 and 9) is supported when FN has the highest last-epoch mean, '
    f"TS the lowest, and a one-sided Welch t-test of FN > TS gives p < {ALPHA}; otherwise it is not supported.",
    'Partial claims ("X and Y close") are reported with their own two-sided Welch t-test: close when '
    f"p >= {ALPHA} (no difference detected), not close when p < {ALPHA}. They do not change the main verdict.",
    "The study notes are checked as (last-epoch minus first-epoch) mean team-0 ED > 0 for Study I and < 0 for "
    "Study II, with a one-sided paired t-test over all replications of the study's figure cases, pooled; "
    f"supported when p < {ALPHA}. The plateau / flattening part of the notes is not tested.",
    "The magnitude of each figure is compared with the paper's y axis (the range its curves were drawn in): "
    "supported when at least half of the figure's epoch means (over replications) lie inside that range. It does "
    "not change the figure's verdict.",
    '"Cannot tell": a case of the group is missing, a group has fewer than 2 replications, a case has no whole '
    'epoch (trend tests: fewer than 2 epochs), or the values have no spread; such tests are "not computable".',
)


def findings(doc: dict) -> list[dict]:
    """``[{key, finding, verdict, sentence, ...}]`` for fig4-fig9, then the notes of Study I and II."""
    out = [figure_finding(spec, doc["groups"][spec.key]) for spec in FIGURES]
    return out + [trend_finding(study, doc["trends"][study]) for study in STUDY_NOTES]


def figure_finding(spec: FigureSpec, g: dict) -> dict:
    """The verdict on one figure's finding, from its group's tests, with its magnitude check."""
    out = _figure_claim(spec, g)
    m = g.get("magnitude")
    if m is not None:
        verdict = SUPPORTS if m["inside"] >= 0.5 else NOT_SUPPORTS
        out["magnitude"] = m | {"verdict": verdict}
        (lo, hi), (a, b) = m["paper_axis"], m["ours"]
        whose = "the paper's magnitude" if verdict == SUPPORTS else "not the paper's magnitude"
        out["sentence"] += (
            f" Magnitude: the curves span {signed(a)} to {signed(b)} energy/turn, the paper's axis {lo:+.2f} to "
            f"{hi:+.2f}; {m['inside']:.0%} of the {m['points']} epoch means lie inside it ({whose})."
        )
    return out


def _figure_claim(spec: FigureSpec, g: dict) -> dict:
    """The verdict on one figure's finding, from its group's tests."""
    head = f'Figure {spec.number} (Study {spec.study}, {spec.role}), paper: "{spec.finding}".'
    out = {"key": spec.key, "finding": spec.finding, "claim": spec.claim, "partial": []}
    if g["reason"]:
        return out | {"verdict": CANNOT_TELL, "sentence": f"{head} This run cannot tell: {g['reason']}."}
    n = ", ".join(f"{p} {g['members'][p]['n']}" for p in PERSONALITIES)
    n_min = min(g["members"][p]["n"] for p in PERSONALITIES)
    means = ", ".join(f"{p} {signed(g['members'][p]['mean'])}" for p in PERSONALITIES)
    a = g["anova"]
    anova_text = f"one-way ANOVA F({a['df_between']}, {a['df_within']}) = {stat(a['f'])}, p = {p_value(a['p'])}"
    if spec.claim == "no_difference":
        verdict = SUPPORTS if a["p"] >= ALPHA else NOT_SUPPORTS
        why = (
            f"no difference detected ({anova_text} >= {ALPHA}; eta^2 = {a['eta_squared']:.2f})"
            if verdict == SUPPORTS
            else f"the personalities differ ({anova_text} < {ALPHA}; eta^2 = {a['eta_squared']:.2f})"
        )
        sentence = f"{head} This run {verdict} it: {why}; last-epoch means {means} (replications: {n})."
        if verdict == SUPPORTS:
            sentence += f" With n = {n_min} replications per personality a small difference could go undetected."
        return out | {"verdict": verdict, "sentence": sentence}
    ranked = sorted(PERSONALITIES, key=lambda p: g["members"][p]["mean"], reverse=True)
    w = g["welch_fn_ts"]["test"]
    if w is None:
        return out | {"verdict": CANNOT_TELL, "sentence": f"{head} This run cannot tell: FN and TS have no spread."}
    fn_best, ts_worst, significant = ranked[0] == "FN", ranked[-1] == "TS", w["p_greater"] < ALPHA
    verdict = SUPPORTS if fn_best and ts_worst and significant else NOT_SUPPORTS
    order = " > ".join(ranked)
    welch_text = (
        f"Welch FN > TS (one-sided) t({w['df']:.1f}) = {w['t']:.2f}, p = {p_value(w['p_greater'])}, "
        f"difference {signed(w['mean_difference'])}, d = {w['cohen_d']:.2f}"
    )
    sentence = (
        f"{head} This run {verdict} the main claim (FN best, TS worst): last-epoch means {means}, order "
        f"{order}; {welch_text}; {anova_text} (replications: {n})."
    )
    if fn_best and ts_worst and not significant:
        sentence += f" FN is highest and TS lowest, but not significantly so with n = {n_min} per personality."
    for pair in g["close_pairs"]:
        t = pair["test"]
        if t is None:
            out["partial"].append({"pair": [pair["a"], pair["b"]], "verdict": CANNOT_TELL})
            sentence += f" {pair['a']} vs {pair['b']}: not computable (no spread)."
            continue
        close = t["p_two_sided"] >= ALPHA
        out["partial"].append({"pair": [pair["a"], pair["b"]], "verdict": SUPPORTS if close else NOT_SUPPORTS})
        sentence += (
            f" {pair['a']} vs {pair['b']}: difference {signed(t['mean_difference'])}, Welch t({t['df']:.1f}) = "
            f"{t['t']:.2f}, p = {p_value(t['p_two_sided'])}, "
            f"{'close (no difference detected)' if close else 'not close (they differ)'}."
        )
    return out | {"verdict": verdict, "sentence": sentence}


def trend_finding(study: str, tr: dict) -> dict:
    """The verdict on a study note, from the pooled paired t-test of last vs first epoch."""
    note, alternative = STUDY_NOTES[study]
    sign = ">" if alternative == "greater" else "<"
    head = f'Study {study} note, paper: "{note}" Checked as last-epoch minus first-epoch mean ED {sign} 0.'
    out = {"key": f"study{study}", "finding": note, "claim": f"last - first {sign} 0"}
    if tr["test"] is None:
        return out | {"verdict": CANNOT_TELL, "sentence": f"{head} This run cannot tell: {tr['reason']}."}
    t = tr["test"]
    numbers = (
        f"mean change {signed(t['mean_difference'])} (first epoch {signed(tr['first_epoch_mean'])}, last "
        f"{signed(tr['last_epoch_mean'])}), paired t-test (one-sided) t({t['df']}) = {t['t']:.2f}, "
        f"p = {p_value(t['p'])}, over {t['n']} replications pooled from {plural(tr['n_cases_used'], 'case')}"
    )
    if tr["n_cases_used"] < tr["n_cases"]:
        numbers += f" ({plural(tr['n_cases'] - tr['n_cases_used'], 'case')} with fewer than 2 epochs left out)"
    if tr["missing_cases"]:
        missing = ", ".join(str(c) for c in tr["missing_cases"])
        sentence = f"{head} This run cannot tell: cases {missing} are missing; on the cases present, {numbers}."
        return out | {"verdict": CANNOT_TELL, "sentence": sentence}
    verdict = SUPPORTS if t["p"] < ALPHA else NOT_SUPPORTS
    sentence = f"{head} This run {verdict} it: {numbers}."
    if verdict == NOT_SUPPORTS and (t["mean_difference"] > 0) == (alternative == "greater"):
        sentence += f" The change has the predicted sign but is not significant with {t['n']} replications."
    return out | {"verdict": verdict, "sentence": sentence}
