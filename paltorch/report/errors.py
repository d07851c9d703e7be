"""The report's error and warning types."""

from __future__ import annotations


class ReportError(ValueError):
    """Input the report cannot use (no such folder, no case outputs, a malformed case); one-line message."""


class ReportWarning(UserWarning):
    """Input the report skips or works around (an incomplete case folder, a duplicate case)."""
