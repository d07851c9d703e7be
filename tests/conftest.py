"""Shared fixtures: the copied Robocode traces and small arenas."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("RL_WARNINGS", "0")

TRACE_DIR = Path(__file__).parent / "data" / "robocode"


@pytest.fixture
def trace_dir() -> Path:
    return TRACE_DIR
