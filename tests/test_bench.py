"""scripts/bench.py runs and prints the documented JSON (a smoke test, no timing asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # heavy: in CI and the full run, not in `-m "not slow"`

ROOT = Path(__file__).resolve().parents[1]


def test_bench_json_rows():
    out = subprocess.run(
        [sys.executable, "scripts/bench.py", "--parts", "arena", "--sizes", "1,3", "--threads", "1",
         "--turns", "20", "--repeats", "1", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    rows = json.loads(out.stdout)["rows"]
    assert [(r["part"], r["B"], r["threads"], r["device"]) for r in rows] == [
        ("arena", 1, 1, "cpu"),
        ("arena", 3, 1, "cpu"),
    ]
    assert all(r["battle_turns_per_s"] > 0 for r in rows)


def test_bench_env_and_train_parts_run():
    out = subprocess.run(
        [sys.executable, "scripts/bench.py", "--parts", "env,train", "--sizes", "2", "--threads", "1",
         "--turns", "5", "--repeats", "1", "--warmup", "5", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    rows = json.loads(out.stdout)["rows"]
    assert [r["part"] for r in rows] == ["env", "train"] and all(r["battle_turns_per_s"] > 0 for r in rows)


def test_bench_paper_part_runs_the_24_cases():
    out = subprocess.run(
        [sys.executable, "scripts/bench.py", "--parts", "paper", "--sizes", "24", "--threads", "1",
         "--turns", "3", "--repeats", "1", "--warmup", "2", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    rows = json.loads(out.stdout)["rows"]
    assert [(r["part"], r["B"]) for r in rows] == [("paper", 24)] and rows[0]["battle_turns_per_s"] > 0


def test_bench_rejects_unknown_part():
    out = subprocess.run(
        [sys.executable, "scripts/bench.py", "--parts", "warp"], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 2 and "unknown part 'warp'" in out.stderr


def test_bench_pymunk_backend_rows():
    out = subprocess.run(
        [sys.executable, "scripts/bench.py", "--parts", "arena", "--sizes", "2", "--threads", "1",
         "--turns", "5", "--repeats", "1", "--backend", "torch,pymunk", "--json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    rows = json.loads(out.stdout)["rows"]
    assert [(r["part"], r["B"], r["backend"]) for r in rows] == [("arena", 2, "torch"), ("arena", 2, "pymunk")]
    assert all(r["battle_turns_per_s"] > 0 for r in rows)
