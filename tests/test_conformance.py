"""Conformance to the real Robocode 1.9.3.9 traces in tests/data/robocode (float64, one batch), both engines."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from paltorch.conformance import BACKENDS, format_reports, load_trace, run_conformance
from tests.cli_runs import run_many

pytestmark = pytest.mark.slow  # heavy: in CI and the full run, not in `-m "not slow"`

ROOT = Path(__file__).resolve().parents[1]
TRACE_DIR = ROOT / "tests" / "data" / "robocode"
TRACES = sorted(p.stem for p in TRACE_DIR.glob("*.json"))


# The compiled engine uses Java's fdlibm atan2 / hypot and reproduces every number bit for bit; the
# torch engine's atan2 / hypot (SLEEF) are 1 ulp off Java's in some bearings and distances (spec §9.3).
TOLERANCE = {"torch": 1e-9, "numba": 0.0}


@pytest.fixture(scope="module", params=BACKENDS)
def reports(request):
    tol = TOLERANCE[request.param]
    return tol, {r.name: r for r in run_conformance(sorted(TRACE_DIR.glob("*.json")), tol, backend=request.param)}


def test_all_public_traces_are_here():
    assert len(TRACES) == 17 and TRACES[0].startswith("a_") and TRACES[-1].startswith("q_")


@pytest.mark.parametrize("name", TRACES)
def test_trace(reports, name):
    tol, by_name = reports
    r = by_name[name]
    assert r.rows_compared > 0
    assert r.passed(tol), format_reports([r], tol)
    assert r.verdict(tol) == "PASS"


def test_events_and_bullets_are_compared(reports):
    reports = reports[1]
    assert reports["h_team"].events_expected == 282
    assert reports["n_deaths_round_end"].bullet_rows > 800
    assert reports["p_bullet_hit_then_ram"].events_expected == 298


def test_the_symmetric_ram_is_named_an_order_effect(reports):
    reports = reports[1]
    (effect,) = reports["d_ramming"].order_effects
    assert effect.startswith("t=11: paltrace.DRamA* and paltrace.DRamB* rammed each other")
    assert not any(reports[name].order_effects for name in TRACES if name != "d_ramming")


def test_bullet_hit_energy_is_the_energy_right_after_the_hit(tmp_path):
    """p t=74: the BulletHit event reports 78.72, the rows (after this turn's ram) 78.12."""
    trace = json.loads((TRACE_DIR / "p_bullet_hit_then_ram.json").read_text())
    hit = next(e for e in trace["robots"][0]["events"] if e["t"] == 74 and e["type"] == "BulletHit")
    assert hit["energy"] == 78.72
    hit["energy"] = 78.12  # the end-of-turn energy, which conformance compared before
    path = tmp_path / "p_end_of_turn.json"
    path.write_text(json.dumps(trace))
    (r,) = run_conformance([path])
    assert r.verdict(1e-9) == "FAIL" and r.events_matched == r.events_expected - 1
    assert "t=74" not in " ".join(r.order_effects)


# A synthetic scene: SNorth and SSouth fire power 3 at T from 200 px above and below in the same tick;
# both bullets hit T in tick 47 (positions 287 and 313). Robocode reports 84 in the BulletHit event of
# the bullet it updates first and 68 in the other (T's energy right after each hit): which one that is
# depends on its random bullet order (spec §16).
def _two_bullet_trace(path: Path, energies: dict[str, float], south_fires: bool = True) -> Path:
    names = ("SNorth*", "SSouth*", "T*")
    hits = {"SNorth*": (287.0, 0.0), "SSouth*": (313.0, math.pi)}  # bullet y and heading
    shooters = ("SNorth*", "SSouth*") if south_fires else ("SNorth*",)
    events = {n: [] for n in names}
    for s in shooters:
        events[s].append({"t": 47, "type": "BulletHit", "name": "T*", "energy": energies[s],
                          "bullet": {"x": 400.0, "y": hits[s][0], "power": 3.0, "heading": hits[s][1]}})  # fmt: skip
        events["T*"].append({"t": 47, "type": "HitByBullet", "name": s, "bearing": -math.pi if s == "SNorth*" else 0.0,
                             "power": 3.0})  # fmt: skip
    scripts = {"SNorth*": "30: fire 3", "SSouth*": "30: fire 3" if south_fires else "0: nop", "T*": "0: nop"}
    trace = {
        "format": "paltorch-robocode-trace/1",
        "battle": {"width": 800, "height": 600, "gunCoolingRate": 0.1, "inactivityTime": 450,
                   "initialPositions": [[400, 100, 0], [400, 500, 180], [400, 300, 0]], "recorded_turns": 50},
        "row_columns": ["t", "state", "x", "y", "heading", "gunHeading", "radarHeading", "velocity", "energy",
                        "gunHeat"],
        "bullet_columns": ["t", "owner", "bulletId", "victim", "state", "x", "y", "heading", "power", "frame"],
        "bullets": [],
        "robots": [{"name": n, "script": scripts[n], "events": events[n],
                    "rows": [[47, "ACTIVE", 400.0, 300.0, 0.0, 0.0, 0.0, 0.0, 68.0 if south_fires else 84.0, 0.0]]
                    if n == "T*" else []} for n in names],
    }  # fmt: skip
    path.write_text(json.dumps(trace))
    return path


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_bullets_on_one_robot_are_an_order_effect(tmp_path, backend):
    # the order Robocode could have drawn that neither engine follows: SSouth's bullet first
    path = _two_bullet_trace(tmp_path / "two_bullets.json", {"SNorth*": 68.0, "SSouth*": 84.0})
    (r,) = run_conformance([path], backend=backend)
    assert not r.passed(1e-9) and r.verdict(1e-9) == "ORDER"
    assert r.rows_compared == 1 and r.unexplained == 0 and r.order_explained >= 1
    assert r.events_expected == 4 and r.events_extra == 0
    (effect,) = r.order_effects
    assert effect.startswith("t=47: T* was hit by 2 bullets (SNorth*, SSouth*): the energies in their BulletHit")
    text = format_reports([r], 1e-9)
    assert "ORDER" in text and "Robocode order effect: t=47: T* was hit by 2 bullets" in text and "FAIL" not in text


def test_one_bullet_with_a_wrong_energy_is_a_plain_failure(tmp_path):
    good = _two_bullet_trace(tmp_path / "one_bullet.json", {"SNorth*": 84.0}, south_fires=False)
    bad = _two_bullet_trace(tmp_path / "one_bullet_wrong.json", {"SNorth*": 80.0}, south_fires=False)
    ok, wrong = run_conformance([good, bad])
    assert ok.verdict(1e-9) == "PASS" and ok.events_expected == 2 and not ok.order_effects
    assert wrong.verdict(1e-9) == "FAIL" and wrong.unexplained == 2 and not wrong.order_effects


def test_disagreements_after_a_ram_of_two_moving_robots_are_order_effects(tmp_path):
    trace = json.loads((TRACE_DIR / "d_ramming.json").read_text())
    after, before = json.loads(json.dumps(trace)), json.loads(json.dumps(trace))
    after["robots"][1]["rows"][20][2] += 1.0  # RamB's x at t=20, after the head-on ram of t=11
    before["robots"][1]["rows"][5][2] += 1.0  # and at t=5, before it
    (tmp_path / "d_after.json").write_text(json.dumps(after))
    (tmp_path / "d_before.json").write_text(json.dumps(before))
    r_after, r_before = run_conformance([tmp_path / "d_after.json", tmp_path / "d_before.json"])
    assert r_after.verdict(1e-9) == "ORDER" and r_after.order_explained == 1
    assert "(order) paltrace.DRamB* r0 t=20 x" in r_after.first_problems[0]
    assert r_before.verdict(1e-9) == "FAIL" and r_before.unexplained == 1
    assert "ORDER" in format_reports([r_after], 1e-9) and "rammed each other" in format_reports([r_before], 1e-9)


def test_unknown_backend():
    with pytest.raises(ValueError, match="unknown backend 'cuda' \\(allowed: torch, numba\\)"):
        run_conformance([TRACE_DIR / "a_accel_stop.json"], backend="cuda")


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
    (tmp_path / "a_accel_stop.json").write_text((TRACE_DIR / "a_accel_stop.json").read_text())
    _two_bullet_trace(tmp_path / "two_bullets.json", {"SNorth*": 68.0, "SSouth*": 84.0})
    (tmp_path / "alone").mkdir()
    one = _two_bullet_trace(tmp_path / "alone" / "one.json", {"SNorth*": 80.0}, south_fires=False)
    runs = run_many("scripts/conformance.py", [
        [str(tmp_path), "--backend", "numba"], [str(one)], [str(tmp_path / "nope.json")],
        ["tests/data/robocode/a_accel_stop.json", "--backend", "cuda"],
    ], preload=("paltorch.conformance",))  # fmt: skip
    ok, fail, missing, unknown = runs  # ok: ORDER is not a failure
    assert ok.returncode == 0 and "PASS" in ok.stdout and "ORDER" in ok.stdout
    assert "numba: 1 passed, 1 order-dependent, 0 failed" in ok.stdout
    assert (
        fail.returncode == 1 and "FAIL" in fail.stdout and "torch: 0 passed, 0 order-dependent, 1 failed" in fail.stdout
    )
    assert missing.returncode == 2 and "does not exist" in missing.stderr and "Traceback" not in missing.stderr
    assert unknown.returncode == 2 and unknown.stdout == ""
    assert unknown.stderr.strip() == "error: --backend must be one of torch, numba (got 'cuda')"
