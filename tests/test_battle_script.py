"""scripts/battle.py: a small match writes the documented JSON and prints the table; bad keys exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_runs import run_many

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_battle_writes_rounds_json(tmp_path):
    out = tmp_path / "results.json"
    run = subprocess.run(
        [sys.executable, "scripts/battle.py", "team_a=sample_team", "team_b=random", "rounds=1", "battles=2",
         f"out={out}"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert "1sts" in run.stdout and "a: sample_team" in run.stdout and "b: random" in run.stdout
    doc = json.loads(out.read_text())
    assert [(r["battle"], r["round"]) for r in doc["rounds"]] == [(0, 0), (1, 0)]
    for row in doc["rounds"]:
        assert set(row) == {"battle", "round", "decided_turn", "winner"}
        assert row["winner"] in ("a", "b", "draw") and row["decided_turn"] > 0


@pytest.mark.slow
def test_battle_rejects_bad_input():
    cases = ((["team_a=robot"], "team_a must be one of"), (["rounds=x"], "rounds must be an integer"),
             (["colour=red"], "unknown argument 'colour=red'"), (["rounds=0"], "rounds must be an integer >= 1"))  # fmt: skip
    runs = run_many("scripts/battle.py", [args for args, _ in cases], preload=("torch", "paltorch.robots.match"))
    for run, (_, message) in zip(runs, cases, strict=True):
        assert run.returncode == 2 and message in run.stderr, run


def test_compare_rounds_on_the_validation_files():
    run = subprocess.run(
        [sys.executable, "scripts/compare_rounds.py", "docs/validation/robocode_myfirstteam.json",
         "docs/validation/paltorch_myfirstteam.json"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    assert "Kolmogorov-Smirnov" in run.stdout and "a/b/draw" in run.stdout
    bad = subprocess.run(
        [sys.executable, "scripts/compare_rounds.py", "missing.json", "docs/validation/paltorch_myfirstteam.json"],
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert bad.returncode == 2 and "not a rounds file" in bad.stderr
