"""Real Robocode 1.9.3.9 battles, headless, for checking exported teams against the real engine.

``play_battle(["sampleteam.MyFirstTeam", "pal.PalTeam*"], rounds=10, seed=1, jars=["pal_team.jar"])``
runs ``robocode/runner/PalBattle.java`` through Robocode's control API in one JVM and returns a
``BattleResult``: per round the decided turn, the winner and each robot's ED (DESIGN §3.7); per robot
its skipped turns, error lines and output. Needs ``apt-get install robocode default-jdk-headless``.
"""

from __future__ import annotations

from paltorch.robocode.battle import RobocodeBattleError, play_battle
from paltorch.robocode.results import BattleResult, RobotLog, RobotRound, RoundResult
from paltorch.robocode.tools import RobocodeMissing, RobocodeTools, find_tools
from paltorch.robocode.workdir import make_workdir

__all__ = [
    "BattleResult", "RobocodeBattleError", "RobocodeMissing", "RobocodeTools", "RobotLog", "RobotRound",
    "RoundResult", "find_tools", "make_workdir", "play_battle",
]  # fmt: skip
