"""Real Robocode against paltorch, within sampling error: the tests of the comparison scripts.

Robocode moves its robots one at a time in a random order each turn and draws its own random
numbers, so the two systems agree in distribution, not round by round. Each quantity is compared
with a two-sample Kolmogorov-Smirnov test (the whole distribution) and Welch's t-test (the means);
a win rate with Fisher's exact test. A test passes when its p-value is at least ``level`` (1 %).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

from paltorch.report.stats import welch

LEVEL = 0.01  # the significance level: a difference is shown at p < 1 %


@dataclass(frozen=True)
class SampleTest:
    """Two samples of one quantity: sizes, means with standard errors, and the tests' p-values."""

    quantity: str
    n_real: int
    n_paltorch: int
    mean_real: float
    se_real: float
    mean_paltorch: float
    se_paltorch: float
    ks_statistic: float | None
    ks_p: float | None
    welch_t: float | None
    welch_p: float | None
    passed: bool

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class RateTest:
    """A rate (e.g. the win rate) in both systems, with Fisher's exact test on the 2 x 2 counts."""

    quantity: str
    n_real: int
    n_paltorch: int
    rate_real: float
    rate_paltorch: float
    fisher_p: float
    passed: bool

    def as_dict(self) -> dict:
        return asdict(self)


def _se(x: np.ndarray) -> float:
    return float(x.std(ddof=1) / np.sqrt(x.size)) if x.size > 1 else float("nan")


def compare_samples(quantity: str, real, paltorch, level: float = LEVEL) -> SampleTest:
    """KS and Welch on two samples ``[n]``; passes if both p >= ``level`` (or a test is not computable:
    two constant, equal samples)."""
    a = np.asarray(real, dtype=np.float64).ravel()
    b = np.asarray(paltorch, dtype=np.float64).ravel()
    ks = stats.ks_2samp(a, b) if a.size and b.size else None
    w = welch(a, b)
    ks_p = None if ks is None else float(ks.pvalue)
    welch_p = None if w is None else w.p_two_sided
    passed = (ks_p is None or ks_p >= level) and (welch_p is None or welch_p >= level)
    return SampleTest(
        quantity, int(a.size), int(b.size), float(a.mean()), _se(a), float(b.mean()), _se(b),
        None if ks is None else float(ks.statistic), ks_p, None if w is None else w.t, welch_p, passed,
    )  # fmt: skip


def compare_rates(quantity: str, real, paltorch, level: float = LEVEL) -> RateTest:
    """Fisher's exact test on the counts of True in two boolean samples."""
    a = np.asarray(real, dtype=bool).ravel()
    b = np.asarray(paltorch, dtype=bool).ravel()
    table = [[int(a.sum()), int(a.size - a.sum())], [int(b.sum()), int(b.size - b.sum())]]
    p = float(stats.fisher_exact(table).pvalue)
    return RateTest(quantity, int(a.size), int(b.size), float(a.mean()), float(b.mean()), p, p >= level)


def format_tests(tests: list[dict]) -> str:
    """The tests as a text table."""
    lines = [f"{'quantity':<28}{'real':>20}{'paltorch':>20}{'KS p':>9}{'Welch p':>9}  verdict"]
    for t in tests:
        if "rate_real" in t:
            real, pal = f"{t['rate_real']:.3f} (n={t['n_real']})", f"{t['rate_paltorch']:.3f} (n={t['n_paltorch']})"
            ks, w = "", f"{t['fisher_p']:.3f}"
        else:
            real = f"{t['mean_real']:.4f} ± {t['se_real']:.4f}"
            pal = f"{t['mean_paltorch']:.4f} ± {t['se_paltorch']:.4f}"
            ks = "-" if t["ks_p"] is None else f"{t['ks_p']:.3f}"
            w = "-" if t["welch_p"] is None else f"{t['welch_p']:.3f}"
        lines.append(f"{t['quantity']:<28}{real:>20}{pal:>20}{ks:>9}{w:>9}  {'agree' if t['passed'] else 'DIFFER'}")
    return "\n".join(lines)


def robocode_health(real: dict, left_out: bool) -> str:
    """One line on the real battles: skipped turns, rounds with a troubled robot, error lines, data files."""
    return (
        f"Robocode: {real['skipped_turns']} skipped turns, {real['troubled_rounds']} rounds with a robot that "
        f"skipped turns or failed{' (left out)' if left_out else ''}, robot errors: {real['errors'] or 'none'}, "
        f"data files read: {real['data_files_read']}"
    )
