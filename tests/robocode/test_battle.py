"""Real Robocode 1.9.3.9 battles through ``paltorch.robocode.play_battle`` (no mocks; skipped without Java
or Robocode): MyFirstTeam against itself, a probe team from a jar, a name that matches nothing, and the
missing-tool message."""

from __future__ import annotations

import math

import pytest

from paltorch.robocode import RobocodeBattleError, RobocodeMissing, find_tools, make_workdir, play_battle
from paltorch.robocode.tools import INSTALL_HINT

MIRROR = ["sampleteam.MyFirstTeam", "sampleteam.MyFirstTeam"]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """One working dir for the module: the mirror battle builds its robot database, the probe test adds a jar."""
    return tmp_path_factory.mktemp("robocode") / "wd"


@pytest.fixture(scope="module")
def mirror(robocode_tools, workdir):
    return play_battle(MIRROR, rounds=3, seed=1, workdir=workdir, tools=robocode_tools)


@pytest.mark.slow
def test_mirror_robots_and_teams(mirror):
    names = [r.name for r in mirror.robots]
    assert len(names) == 10 and [r.team for r in mirror.robots] == [0] * 5 + [1] * 5
    assert names[0] == "sampleteam.MyFirstLeader (1)" and names[5] == "sampleteam.MyFirstLeader (6)"
    assert all("MyFirstDroid" in n for i, n in enumerate(names) if i % 5)
    assert len(set(names)) == 10  # duplicates are numbered over the battle: (1) ... (10)
    assert [r.team_name for r in mirror.robots] == ["sampleteam.MyFirstTeam (1)"] * 5 + [
        "sampleteam.MyFirstTeam (2)"
    ] * 5


@pytest.mark.slow
def test_mirror_rounds(mirror):
    assert len(mirror.rounds) == 3 and [r.round for r in mirror.rounds] == [0, 1, 2]
    assert mirror.total_turns == sum(r.turns for r in mirror.rounds)
    for rnd in mirror.rounds:
        assert [r.energy_start for r in rnd.robots] == [200.0, 120, 120, 120, 120] * 2  # leaders first
        assert 1 <= rnd.decided_turn <= rnd.turns
        assert rnd.winner in (-1, 0, 1)
        survivors = {r.team for r in rnd.robots if r.turns_fought == rnd.decided_turn and r.energy_final > 0}
        assert survivors == ({rnd.winner} if rnd.winner >= 0 else set())
        for r in rnd.robots:
            assert 1 <= r.turns_fought <= rnd.decided_turn
            assert r.energy_final == 0 or r.turns_fought == rnd.decided_turn  # the dead have 0
            assert math.isclose(r.ed, (r.energy_final - r.energy_start) / max(r.turns_fought, 1), rel_tol=1e-12)
        for team in (0, 1):
            eds = [r.ed for r in rnd.robots if r.team == team]
            assert math.isclose(rnd.team_ed[team], sum(eds) / len(eds), rel_tol=1e-12)


@pytest.mark.slow
def test_mirror_clean_and_timed(mirror):
    assert mirror.skipped_turns == 0 and mirror.failures == {} and mirror.battle_errors == ()
    assert all("MyFirstDroid ready." in r.output for r in mirror.robots[1:5])  # what the droids print
    assert 0 < mirror.in_rounds_s <= mirror.battle_s < mirror.process_s
    assert len(mirror.scores) == 2 and sum(s["firsts"] for s in mirror.scores) <= 3


@pytest.mark.slow
def test_probe_team_jar(robocode_tools, workdir, probe_team_jar):
    result = play_battle(["sampleteam.MyFirstTeam", "probe.ProbeTeam"], rounds=1, seed=2, jars=[probe_team_jar],
                         workdir=workdir, tools=robocode_tools)  # fmt: skip
    leader, faulty = result.robots[5:]
    assert (leader.name, faulty.name) == ("probe.Leader 1.0", "probe.Faulty 1.0")  # a jar's robots carry their version
    assert [r.energy_start for r in result.rounds[0].robots[5:]] == [200.0, 120.0]
    assert "probe: leader probe.Leader 1.0 round 0" in leader.output
    assert leader.skipped_turns >= 1 and "skipped turn 31" in leader.output  # it slept 150 ms in turn 30
    assert any("IllegalStateException: probe boom in round 0" in line for line in faulty.errors)
    assert result.skipped_turns == leader.skipped_turns and set(result.failures) == {faulty.name}


@pytest.mark.slow
def test_unknown_name(robocode_tools, tmp_path):
    with pytest.raises(RobocodeBattleError, match="no robot or team matched sampleteam.NoSuchTeam") as e:
        play_battle(["sampleteam.MyFirstTeam", "sampleteam.NoSuchTeam"], rounds=1, seed=1, tools=robocode_tools)
    assert "\n" not in str(e.value)


@pytest.mark.parametrize("kwargs", [{"java": "no-such-java-for-paltorch"}, {"jar": "/no/such/robocode.jar"}])
def test_missing_tool(kwargs):
    with pytest.raises(RobocodeMissing) as e:
        find_tools(**kwargs)
    message = str(e.value)
    assert "\n" not in message and INSTALL_HINT in message and next(iter(kwargs.values())) in message


def test_workdir(tmp_path, robocode_tools):
    jar = tmp_path / "x.jar"
    jar.write_bytes(b"PK\x05\x06" + bytes(18))  # an empty zip
    wd = make_workdir(tmp_path / "wd", jars=[jar], cpu_constant_ms=20, data=robocode_tools.data)
    assert (wd / "robots" / "sampleteam").is_dir() and (wd / "robots" / "x.jar").is_file()
    assert "robocode.cpu.constant=20000000" in (wd / "config" / "robocode.properties").read_text().splitlines()
    (wd / "robots" / "robot.database").write_bytes(b"")
    make_workdir(wd, jars=[jar], cpu_constant_ms=None)  # the same jar: the database stays
    assert (wd / "robots" / "robot.database").exists()
    assert "robocode.cpu.constant" not in (wd / "config" / "robocode.properties").read_text()
    jar.write_bytes(b"PK\x05\x06" + bytes(17) + b"\x01")
    make_workdir(wd, jars=[jar])  # a changed jar: the database goes
    assert not (wd / "robots" / "robot.database").exists()
    with pytest.raises(FileNotFoundError, match="robot jar"):
        make_workdir(wd, jars=[tmp_path / "none.jar"])
