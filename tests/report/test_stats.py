"""ANOVA, Welch and paired t-tests and Holm's correction against the textbook formulas, on small hand-made arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import special

from paltorch.report.stats import anova, holm, paired, welch

GROUPS = [np.array([1.0, 2.0, 3.0]), np.array([2.0, 4.0, 6.0, 8.0]), np.array([5.0, 5.5, 7.0])]


def test_anova_matches_hand_formulas():
    k, pooled = len(GROUPS), np.concatenate(GROUPS)
    n, grand = pooled.size, pooled.mean()
    ss_between = sum(g.size * (g.mean() - grand) ** 2 for g in GROUPS)
    ss_within = sum(((g - g.mean()) ** 2).sum() for g in GROUPS)
    f = (ss_between / (k - 1)) / (ss_within / (n - k))
    res = anova(GROUPS)
    assert (res.df_between, res.df_within) == (2, 7)
    assert res.f == pytest.approx(f, rel=1e-12)
    assert res.p == pytest.approx(special.fdtrc(k - 1, n - k, f), rel=1e-10)  # F survival function
    assert res.eta_squared == pytest.approx(ss_between / (ss_between + ss_within), rel=1e-12)


def test_welch_matches_hand_formulas():
    a, b = GROUPS[1], GROUPS[2]
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    t = (a.mean() - b.mean()) / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))  # Welch-Satterthwaite
    res = welch(a, b)
    assert res.t == pytest.approx(t, rel=1e-12) and res.df == pytest.approx(df, rel=1e-12)
    assert res.p_two_sided == pytest.approx(2 * special.stdtr(df, -abs(t)), rel=1e-10)
    assert res.p_greater == pytest.approx(special.stdtr(df, -t), rel=1e-10)
    assert res.mean_difference == pytest.approx(a.mean() - b.mean())
    assert res.cohen_d == pytest.approx((a.mean() - b.mean()) / math.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2))
    assert welch(b, a).p_greater == pytest.approx(1 - res.p_greater, rel=1e-10)
    half = special.stdtrit(df, 0.975) * math.sqrt(va + vb)  # t quantile times the Welch standard error
    assert (res.ci_low, res.ci_high) == pytest.approx(
        (res.mean_difference - half, res.mean_difference + half), rel=1e-10
    )


def test_holm_steps_down_over_the_family():
    """m = 4: the smallest p times 4, the next times 3 (but never below the one before), ...; None is no test."""
    adjusted = holm([0.01, None, 0.04, 0.03, 0.5])
    assert adjusted == pytest.approx([0.04, None, 0.09, 0.09, 0.5])  # 0.01*4, -, max(0.03*3, 0.04*2), 0.03*3, 0.5*1
    assert holm([0.3, 0.6]) == pytest.approx([0.6, 0.6]) and holm([]) == [] and holm([0.9, 0.8]) == [1.0, 1.0]


def test_paired_matches_hand_formulas():
    before, after = np.array([1.0, 2.0, 3.0, 4.0]), np.array([1.5, 2.1, 3.9, 4.2])
    d = after - before
    t = d.mean() / (d.std(ddof=1) / math.sqrt(d.size))
    res = paired(after, before, "greater")
    assert (res.df, res.n, res.alternative) == (3, 4, "greater")
    assert res.t == pytest.approx(t, rel=1e-12) and res.mean_difference == pytest.approx(d.mean())
    assert res.p == pytest.approx(special.stdtr(3, -t), rel=1e-10)
    assert paired(after, before, "less").p == pytest.approx(1 - res.p, rel=1e-10)


def test_not_computable():
    one = np.array([1.0])
    assert anova([one, GROUPS[0]]) is None and anova([GROUPS[0]]) is None  # n < 2, or a single group
    assert anova([np.ones(3), np.ones(4)]) is None  # every value equal
    assert welch(one, GROUPS[0]) is None and welch(np.ones(3), np.ones(3)) is None
    assert paired(one, one) is None and paired(np.arange(3.0) + 1, np.arange(3.0)) is None  # constant difference
