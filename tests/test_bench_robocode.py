"""scripts/bench_robocode.py: the paltorch rows, the skip message without Robocode, bad input (no timing asserted)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_runs import run_many

ROOT = Path(__file__).resolve().parents[1]
ROBOCODE_JAR = Path("/usr/share/java/robocode.jar")


def _bench(*args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "scripts/bench_robocode.py", "--sizes", "1,2", "--backend", "torch", "--threads", "1",
           "--seconds", "0.3", "--warmup", "1", "--pal-rounds", "0", *args]  # fmt: skip
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)


def test_paltorch_rows_and_the_skip_message_without_robocode(tmp_path):
    out = _bench("--jar", str(tmp_path / "missing.jar"), "--workdir", str(tmp_path / "wd"), "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["skipped"].startswith("real Robocode skipped: ")
    assert "missing.jar" in doc["skipped"] or "not found" in doc["skipped"]
    assert doc["skipped"] in out.stderr
    rows = doc["rows"]
    assert [(r["engine"], r["backend"], r["B"], r["threads"]) for r in rows] == [
        ("paltorch", "torch", 1, 1),
        ("paltorch", "torch", 2, 1),
    ]
    assert all(r["battle_turns"] > 0 and r["battle_turns_per_s"] > 0 and "x_overall" not in r for r in rows)


BAD_INPUT = [
    (["--backend", "warp"], "--backend: unknown backend 'warp' (allowed: numba, torch, pymunk)"),
    (["--sizes", "0"], "--sizes takes a comma list of integers >= 1, got '0'"),
    (["--rounds", "0"], "--rounds must be >= 1, got 0"),
    (["--cpu-constant-ms", "x"], "--cpu-constant-ms must be 'auto' or a number > 0, got 'x'"),
]


def test_bad_input_is_one_line():
    runs = run_many("scripts/bench_robocode.py", [args for args, _ in BAD_INPUT], preload=("torch",))
    for out, (_, message) in zip(runs, BAD_INPUT, strict=True):
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out


@pytest.mark.slow
@pytest.mark.skipif(
    shutil.which("javac") is None or not ROBOCODE_JAR.is_file(), reason="real Robocode not installed (a benchmark)"
)
def test_real_robocode_rows_and_ratios(tmp_path):
    """The MyFirstTeam rows and the rebuilt PAL system's rows of one run."""
    out = _bench("--rounds", "1", "--workdir", str(tmp_path / "wd"), "--pal-rounds", "2", "--pal-sizes", "1,3",
                 "--json")  # fmt: skip
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    real, *ours = doc["rows"]
    assert real["engine"] == "robocode 1.9.3.9" and real["rounds"] == 1 and real["battle_turns"] > 0
    assert 0 < real["in_rounds_s"] <= real["seconds"] < real["process_s"]
    for r in ours:
        assert r["x_overall"] == pytest.approx(r["battle_turns_per_s"] / real["battle_turns_per_s"])
    assert doc["pal_skipped"] is None
    real, *ours = doc["pal_rows"]
    assert (real["engine"], real["case"], real["B"], real["rounds"]) == ("robocode 1.9.3.9", "pal", 1, 2)
    assert real["skipped_turns"] == 0
    assert [(r["engine"], r["backend"], r["B"]) for r in ours] == [("paltorch", "numba", 1), ("paltorch", "numba", 3)]
    for r in ours:
        assert r["x_turns"] == pytest.approx(r["battle_turns_per_s"] / real["battle_turns_per_s"])
