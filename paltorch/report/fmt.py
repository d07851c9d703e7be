"""Number formatting shared by the findings and report.md (None = not available)."""

from __future__ import annotations


def signed(x: float | None) -> str:
    """An ED or a difference, 4 decimals with a sign; rounding noise never shows as -0.0000."""
    return "-" if x is None else f"{round(x, 4) + 0.0:+.4f}"


def pm(mean: float | None, se: float | None) -> str:
    """``mean ± SE``."""
    return "-" if mean is None else f"{signed(mean)} ± {se:.4f}"


def p_value(p: float | None) -> str:
    return "n/a" if p is None else f"{p:.3g}"


def stat(x: float | None, spec: str = ".2f") -> str:
    """A test statistic; None stands for the infinite F or t that JSON cannot hold."""
    return "inf" if x is None else format(x, spec)


def pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def plural(count: int, noun: str) -> str:
    return f"{count} {noun}{'' if count == 1 else 's'}"
