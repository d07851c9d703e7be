"""The Java PAL robot in real Robocode 1.9.3.9: exported from a ``debug=fast`` run, it loads and plays.

Real Robocode, real javac, real training runs; skipped (with the reason) where Java or Robocode is
missing, except the bad-input checks that need neither.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from paltorch.config_store import register_configs
from paltorch.robocode import play_battle
from paltorch.robocode.export import DATA_QUOTA, ExportError, export_case, export_team, fresh_case, read_case
from paltorch.robocode.paltorch_side import case_config, play_case, run_config
from paltorch.training import run
from scripts import export_robocode, robocode_eval
from scripts.robocode_learn import CONF_DIR

MYFIRSTTEAM = "sampleteam.MyFirstTeam"
QUIET = ["logger.tensorboard=false", "logger.progress=false", "logger.qtable_images=false", "logger.battle_clip=false"]


def config(out, *overrides: str):
    register_configs(CONF_DIR)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("config", overrides=["debug=fast", *QUIET, f"out_dir={out}", *overrides])
    return OmegaConf.to_object(cfg)


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    """A finished ``debug=fast`` run (2 replications x 4 rounds)."""
    out = tmp_path_factory.mktemp("fast_run")
    run(config(out))
    return out


def pal_robots(battle):
    return [r for r in battle.robots if r.name.startswith("paltorch.PalRobot")]


@pytest.mark.slow
def test_an_exported_debug_run_plays_three_rounds_against_myfirstteam(fast_run, robocode_tools, tmp_path):
    info = export_team(fast_run, tmp_path / "pal_team.jar", replication=1)
    battle = play_battle([info.team, MYFIRSTTEAM], 3, seed=1, jars=[info.jar], tools=robocode_tools)
    assert battle.failures == {} and battle.battle_errors == ()
    assert sum(bool(r.troubled) for r in battle.rounds) <= 1  # Robocode may stop a robot for a round (results.py)
    assert battle.skipped_turns == 0
    robots = pal_robots(battle)
    assert len(robots) == 5 and all(r.team == 0 for r in robots)
    for k, robot in enumerate(robots):  # every robot read its settings and its own tables
        loaded = f"PAL loaded pal_{info.version}.properties and q_{info.version}_t0_r{k}.bin: team 0 robot {k}"
        assert loaded in robot.output, robot.output[:500]
        assert "greedy, epsilon 0.0" in robot.output
    assert len(battle.rounds) == 3 and all(r.decided_turn > 0 for r in battle.rounds)
    assert [r.energy_start for r in battle.rounds[0].robots[:5]] == [200.0, 100.0, 100.0, 100.0, 100.0]
    assert info.data_bytes < DATA_QUOTA


@pytest.mark.slow
def test_a_learning_export_writes_its_tables_at_the_battle_end(fast_run, robocode_tools, tmp_path):
    info = export_team(fast_run, tmp_path / "pal_learning.jar", learn=True)
    wd = tmp_path / "wd"
    battle = play_battle([info.team, MYFIRSTTEAM], 2, seed=2, jars=[info.jar], workdir=wd, tools=robocode_tools)
    assert battle.failures == {} and battle.skipped_turns == 0
    assert all("learning, epsilon 0.1" in r.output for r in pal_robots(battle))
    data = wd / "robots" / ".data" / "paltorch" / "PalRobot.data"
    exported = read_case(fast_run, 0).tables
    for k in range(5):
        learned = np.frombuffer((data / f"learned_{info.version}_t0_r{k}.bin").read_bytes(), dtype=">f8")
        start = np.concatenate([exported[role][0, k].ravel() for role in ("commander", "driver", "gunner")])
        assert learned.shape == start.shape and not np.array_equal(learned, start)  # it learned
    assert sum(p.stat().st_size for p in data.iterdir()) <= DATA_QUOTA


@pytest.mark.slow
def test_two_pal_teams_of_one_jar_tell_each_other_apart(robocode_tools, tmp_path):
    cfg = config(tmp_path, "opponent=learning", "commander=FN")
    ct = fresh_case(cfg, cfg.cases()[0])
    assert ct.pal_teams == (0, 1)
    info = export_case(ct, tmp_path / "study2.jar", learn=True)
    battle = play_battle([info.team, info.team], 1, seed=3, jars=[info.jar], tools=robocode_tools)
    assert battle.failures == {} and battle.skipped_turns == 0
    robots = pal_robots(battle)
    assert len(robots) == 10
    for k, robot in enumerate(robots):  # copy k + 1 of the class plays robot k % 5 of team k // 5
        assert f"team {k // 5} robot {k % 5}" in robot.output, robot.output[:500]


@pytest.mark.slow
def test_two_exports_share_the_data_folder_and_play_each_other(fast_run, robocode_tools, tmp_path):
    # Robocode 1.9.3.9 keeps one data folder per class for every jar of it: each export's files carry its version
    first = export_team(fast_run, tmp_path / "first.jar", replication=0)
    second = export_team(fast_run, tmp_path / "second.jar", replication=1)
    assert first.version != second.version
    wd = tmp_path / "wd"
    battle = play_battle([first.team, second.team], 1, seed=4, jars=[first.jar, second.jar], workdir=wd,
                         tools=robocode_tools)  # fmt: skip
    assert battle.failures == {} and battle.skipped_turns == 0
    robots = pal_robots(battle)
    for k, robot in enumerate(robots):
        version = first.version if k < 5 else second.version
        assert robot.name.startswith(f"paltorch.PalRobot {version}")
        assert f"q_{version}_t0_r{k % 5}.bin: team 0 robot {k % 5}" in robot.output, robot.output[:500]
    names = {p.name for p in (wd / "robots" / ".data" / "paltorch" / "PalRobot.data").iterdir()}
    assert {f"pal_{first.version}.properties", f"pal_{second.version}.properties"} <= names


@pytest.mark.slow
def test_greedy_evaluation_gives_both_sides_per_round(fast_run, robocode_tools, capsys, tmp_path):
    plot = tmp_path / "ed.png"
    code = robocode_eval.main([str(fast_run), "--rounds", "4", "--battles", "2", "--jobs", "2", "--json", "--plot",
                               str(plot)])  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert code in (0, 1)
    assert len(out["real"]["team_ed"]) == 4 and len(out["paltorch"]["team_ed"]) == 4
    assert out["real"]["skipped_turns"] == 0 and out["real"]["errors"] == {} and out["real"]["data_files_read"]
    assert [t["quantity"] for t in out["tests"]] == ["team_ed", "opponent_ed", "decided_turn", "win_rate"]
    assert out["passed"] == out["tests"][0]["passed"]


@pytest.mark.slow
def test_greedy_paltorch_play_keeps_the_tables_and_is_repeatable(fast_run):
    ct = read_case(fast_run, 1)
    cfg = case_config(run_config(fast_run), ct.case["name"], 3, 2, seed=5, greedy=True)
    assert cfg.learner.epsilon == 0.0 and cfg.learner.alpha == 0.0 and cfg.arena.max_round_turns is None
    a, b = play_case(cfg, ct.tables), play_case(cfg, ct.tables)
    assert a.team_ed.shape == (3, 2, 2) and np.array_equal(a.team_ed, b.team_ed)
    assert (a.decided_turn > 60).any()  # the debug preset's 60-turn truncation is off


# ---- bad input: one line, exit 2 ----


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    return err


def test_export_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    assert export_robocode.main([str(tmp_path), "--out", str(tmp_path / "x.jar")]) == 2
    assert "not a run folder" in one_line_error(capsys)


@pytest.mark.slow
def test_export_refuses_a_replication_out_of_range(fast_run, tmp_path, capsys):
    assert export_robocode.main([str(fast_run), "--replication", "2", "--out", str(tmp_path / "x.jar")]) == 2
    assert "--replication 2 is out of range: the case has 2 (0..1)" in one_line_error(capsys)
    assert robocode_eval.main([str(fast_run), "--rounds", "3", "--replication", "-1"]) == 2
    assert "--replication -1 is out of range" in one_line_error(capsys)


def test_export_refuses_tables_beyond_the_data_quota(tmp_path):
    cfg = config(tmp_path, "opponent=learning")
    cfg.arena = dataclasses.replace(cfg.arena, robots_per_team=14)  # 2 teams x 14 robots x 7,488 bytes
    with pytest.raises(ExportError, match="above Robocode's data quota of 200,000"):
        export_case(fresh_case(cfg, cfg.cases()[0]), tmp_path / "x.jar")


@pytest.mark.slow
def test_export_without_a_jdk_says_what_to_install(fast_run, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))  # no java, no javac
    assert export_robocode.main([str(fast_run), "--out", str(tmp_path / "x.jar")]) == 2
    err = one_line_error(capsys)
    assert "'javac' (not on PATH)" in err and "apt-get install robocode default-jdk-headless" in err


def test_learning_script_refuses_bad_input_in_one_line(capsys):
    from scripts import robocode_learn

    assert robocode_learn.main(["--replications", "0", "--rounds", "5"]) == 2
    assert "--replications must be >= 1, got 0" in one_line_error(capsys)
    assert robocode_learn.main(["--replications", "1", "--rounds", "1", "commander=XX"]) == 2
    assert "commander" in one_line_error(capsys)
    assert robocode_learn.main(["--replications", "1", "--rounds", "1", "experiment=paper"]) == 2
    assert "robocode_learn.py plays one" in one_line_error(capsys)


@pytest.mark.slow
def test_export_refuses_damaged_tables_in_one_line(fast_run, tmp_path, capsys):
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(fast_run, copy)
    (copy / "qtables.pt").write_bytes(b"not a torch file")
    assert export_robocode.main([str(copy), "--out", str(tmp_path / "x.jar")]) == 2
    assert "qtables.pt is damaged" in one_line_error(capsys)
