"""``python -m paltorch.compiled.warmup``: a bad part is one line and exit 2, before anything compiles."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_bad_part_is_one_line_and_exit_2():
    run = subprocess.run(
        [sys.executable, "-m", "paltorch.compiled.warmup", "--part", "fused,nope"],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr == "error: part must be one of ['fused', 'engine', 'env', 'match'], got 'nope'\n"
