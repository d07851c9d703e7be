"""The report's tests, through scipy.stats and statsmodels: one-way ANOVA, Welch's t-test (with the confidence
interval of the difference), the paired t-test, and Holm's correction for a family of tests.

Each returns None when it is not computable (a group with fewer than 2 values, or no spread beyond
rounding error, where scipy warns of catastrophic cancellation), so callers can say so instead of
printing NaN or a meaningless t.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy import stats
from statsmodels.stats.multitest import multipletests

Alternative = Literal["two-sided", "greater", "less"]


@dataclass(frozen=True)
class Anova:
    """One-way ANOVA of k groups, N values in all."""

    f: float
    df_between: int  # k - 1
    df_within: int  # N - k
    p: float
    eta_squared: float  # effect size: between-group sum of squares / total sum of squares


@dataclass(frozen=True)
class Welch:
    """Welch's unequal-variance t-test of a against b (t > 0 when a's mean is higher)."""

    t: float
    df: float  # Welch-Satterthwaite
    p_two_sided: float
    p_greater: float  # one-sided, H1: mean(a) > mean(b)
    mean_a: float
    mean_b: float
    mean_difference: float  # mean(a) - mean(b)
    cohen_d: float  # mean_difference / sqrt((var_a + var_b) / 2)
    ci_low: float  # 95% confidence interval of mean_difference (Welch-Satterthwaite t)
    ci_high: float


@dataclass(frozen=True)
class Paired:
    """Paired t-test of after - before over n pairs, one- or two-sided."""

    t: float
    df: int  # n - 1
    p: float
    alternative: Alternative
    mean_difference: float  # mean(after - before)
    n: int
    ci_low: float  # 95% two-sided confidence interval of mean_difference (t with n - 1 df)
    ci_high: float


def anova(groups: Sequence[np.ndarray]) -> Anova | None:
    """One-way ANOVA across ``groups`` (each [n_i], n_i >= 2); None if not computable."""
    groups = [np.asarray(g, dtype=np.float64) for g in groups]
    if len(groups) < 2 or min(g.size for g in groups) < 2:
        return None
    pooled = np.concatenate(groups)
    if _constant(pooled):  # every value equal: F is 0/0
        return None
    ss_total = float(((pooled - pooled.mean()) ** 2).sum())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns on constant groups; F = inf is still a valid answer
        res = stats.f_oneway(*groups)
    ss_between = float(sum(g.size * (g.mean() - pooled.mean()) ** 2 for g in groups))
    return Anova(
        float(res.statistic), len(groups) - 1, pooled.size - len(groups), float(res.pvalue), ss_between / ss_total
    )


def welch(a: np.ndarray, b: np.ndarray) -> Welch | None:
    """Welch's t-test of ``a`` [n_a] against ``b`` [n_b] (each n >= 2); None if not computable."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.size < 2 or b.size < 2:
        return None
    if _constant(a) and _constant(b):  # no spread in either group: t is x/0
        return None
    va, vb = a.var(ddof=1), b.var(ddof=1)
    two = stats.ttest_ind(a, b, equal_var=False)
    greater = stats.ttest_ind(a, b, equal_var=False, alternative="greater")
    diff = float(a.mean() - b.mean())
    ci = two.confidence_interval(0.95)
    return Welch(
        float(two.statistic),
        float(two.df),
        float(two.pvalue),
        float(greater.pvalue),
        float(a.mean()),
        float(b.mean()),
        diff,
        diff / math.sqrt((va + vb) / 2),
        float(ci.low),
        float(ci.high),
    )


def holm(p_values: Sequence[float | None]) -> list[float | None]:
    """Holm's step-down adjustment of a family of p values (statsmodels' ``multipletests``; None: a
    test not computable, left out of the family): the adjusted p of the i-th smallest of m is
    ``max_{j <= i} min(1, (m - j + 1) p_(j))``. It controls the family-wise error rate for any
    dependence between the tests (Holm 1979)."""
    known = [i for i, p in enumerate(p_values) if p is not None]
    out: list[float | None] = [None] * len(p_values)
    if known:
        adjusted = multipletests([p_values[i] for i in known], method="holm")[1]
        for i, p in zip(known, adjusted, strict=True):
            out[i] = float(p)
    return out


def paired(after: np.ndarray, before: np.ndarray, alternative: Alternative = "two-sided") -> Paired | None:
    """Paired t-test of ``after - before`` ([n] each, n >= 2); None if not computable."""
    after, before = np.asarray(after, dtype=np.float64), np.asarray(before, dtype=np.float64)
    d = after - before
    if d.size < 2 or _constant(d):
        return None
    res = stats.ttest_rel(after, before, alternative=alternative)
    ci = stats.ttest_rel(after, before).confidence_interval(0.95)  # two-sided, whatever the test's alternative
    return Paired(
        float(res.statistic), d.size - 1, float(res.pvalue), alternative, float(d.mean()), d.size, float(ci.low),
        float(ci.high),
    )  # fmt: skip


def _constant(x: np.ndarray) -> bool:
    """No spread beyond float64 rounding of values of this size."""
    return float(np.ptp(x)) <= 1e-12 * max(float(np.abs(x).max()), 1e-300)
