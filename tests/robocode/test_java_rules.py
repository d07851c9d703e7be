"""The Java PAL robot's numbers are paltorch's (robocode/paltorch/Rules.java against the Python modules).

No Java needed: the constants are read from the source.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from paltorch.arena import constants as arena
from paltorch.robots import perception, programs
from paltorch.robots.roles import commander, driver, gunner

RULES = Path(__file__).resolve().parents[2] / "robocode" / "paltorch" / "Rules.java"


def _java_value(text: str):
    text = text.strip()
    if text.startswith("{"):
        return tuple(_java_value(v) for v in text.strip("{}").split(","))
    if text == "Double.POSITIVE_INFINITY":
        return math.inf
    if text in ("true", "false"):
        return text == "true"
    if text.startswith('"'):
        return text.strip('"')
    if text.startswith("-(1L << "):
        return -(1 << int(text[len("-(1L << ") : -1]))
    return float(text) if "." in text else int(text)


def java_constants() -> dict:
    """NAME -> value of every ``static final`` constant of Rules.java (``A = 0, B = 1`` lists too)."""
    source = RULES.read_text()
    out = {}
    for line in source.splitlines():
        line = line.split("//")[0].strip()
        if not line.startswith("static final"):
            continue
        body = line.split(" ", 3)[3].rstrip(";")
        if "{" in body:
            name, value = body.split(" = ", 1)
            out[name.strip()] = _java_value(value)
            continue
        for part in body.split(","):
            name, value = part.split("=")
            out[name.strip()] = _java_value(value)
    return out


PYTHON = {
    "COMMANDER": programs.ROLES.index("commander"),
    "DRIVER": programs.ROLES.index("driver"),
    "GUNNER": programs.ROLES.index("gunner"),
    "NUM_ROLES": len(programs.ROLES),
    "ROLE_NAMES": tuple(programs.ROLES),
    "NUM_ACTIONS": (commander.NUM_ACTIONS, driver.NUM_ACTIONS, gunner.NUM_ACTIONS),
    "NUM_STATES": perception.NUM_STATES,
    "HELP_ATTACKER": commander.HELP_ATTACKER,
    "CLOSEST_ENEMY": commander.CLOSEST_ENEMY,
    "LAST_SHOOTER": commander.LAST_SHOOTER,
    "TEAMMATES_TARGET": commander.TEAMMATES_TARGET,
    "LOCKS_RADAR": commander.LOCKS_RADAR,
    "RADAR_SWEEP": commander.RADAR_SWEEP,
    "DO_NOT_MOVE": driver.DO_NOT_MOVE,
    "ADVANCE": driver.ADVANCE,
    "RETREAT": driver.RETREAT,
    "SPREAD_OUT": driver.SPREAD_OUT,
    "RANDOM": driver.RANDOM,
    "DO_NOT_FIRE": gunner.DO_NOT_FIRE,
    "FIRE_AT_TARGET": gunner.FIRE_AT_TARGET,
    "FIRE_AT_GROUP": gunner.FIRE_AT_GROUP,
    "LEAD_TARGET": gunner.LEAD_TARGET,
    "LOW_ENERGY": perception.LOW_ENERGY,
    "TEAM_NEAR": perception.TEAM_NEAR,
    "TEAM_FAR": perception.TEAM_FAR,
    "ENEMY_SPREAD": perception.ENEMY_SPREAD,
    "STATE_RADICES": perception.STATE_RADICES,
    "NEVER": perception.NEVER,
    "HIT_REWARD_SCALE": programs.HIT_REWARD_SCALE,
    "BULLET_SPEED_BASE": arena.BULLET_SPEED_BASE,
    "BULLET_SPEED_PER_POWER": arena.BULLET_SPEED_PER_POWER,
    "ROBOT_HALF_WIDTH": arena.ROBOT_HALF_WIDTH,
    "DEGREES_TO_RADIANS": arena.DEGREES_TO_RADIANS,
}


def test_every_java_constant_is_checked():
    assert set(java_constants()) == set(PYTHON)


@pytest.mark.parametrize("name", sorted(PYTHON))
def test_java_constant_equals_python(name):
    assert java_constants()[name] == PYTHON[name], name
