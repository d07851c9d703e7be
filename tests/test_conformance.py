"""Conformance to the real Robocode 1.9.3.9 traces in tests/data/robocode (float64, one batch)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from paltorch.conformance import format_reports, load_trace, run_conformance

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def reports(trace_dir_module):
    return {r.name: r for r in run_conformance(sorted(trace_dir_module.glob("*.json")))}


@pytest.fixture(scope="module")
def trace_dir_module():
    return ROOT / "tests" / "data" / "robocode"


TRACES = sorted(p.stem for p in (ROOT / "tests" / "data" / "robocode").glob("*.json"))


def test_all_public_traces_are_here():
    assert len(TRACES) == 15 and TRACES[0].startswith("a_") and TRACES[-1].startswith("o_")


@pytest.mark.parametrize("name", TRACES)
def test_trace(reports, name):
    r = reports[name]
    assert r.rows_compared > 0
    assert r.passed(1e-9), format_reports([r], 1e-9)


def test_events_and_bullets_are_compared(reports):
    assert reports["h_team"].events_expected == 282
    assert reports["n_deaths_round_end"].bullet_rows > 800


def test_bad_trace_files(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_trace(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        load_trace(bad)
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"format": "paltorch-robocode-trace/1", "battle": {}, "robots": [], "row_columns": []}))
    with pytest.raises(ValueError, match="battle.width"):
        load_trace(wrong)


def test_script_exit_codes(tmp_path):
    ok = subprocess.run([sys.executable, "scripts/conformance.py", "tests/data/robocode/a_accel_stop.json"],
                        cwd=ROOT, capture_output=True, text=True)  # fmt: skip
    assert ok.returncode == 0 and "PASS" in ok.stdout
    missing = subprocess.run([sys.executable, "scripts/conformance.py", str(tmp_path / "nope.json")],
                             cwd=ROOT, capture_output=True, text=True)  # fmt: skip
    assert missing.returncode == 2 and "does not exist" in missing.stderr and "Traceback" not in missing.stderr
