"""Robocode 1.9.3.9 robot names and isTeammate, as confirmed in real battles (names.py)."""

from __future__ import annotations

from paltorch.robots.names import DROID_CLASS, LEADER_CLASS, believed_teammates, robot_names, team_classes

TEAMS = [0] * 5 + [5] * 5


def mates_of(classes, i):
    row = believed_teammates(classes, TEAMS)[i]
    return [j for j, m in enumerate(row) if m]


def test_names_of_myfirstteam_vs_myfirstteam():
    names, entries = robot_names(team_classes(["sample_team", "sample_team"], 5))
    assert names[0] == f"{LEADER_CLASS} (1)" and names[4] == f"{DROID_CLASS} (5)"
    assert names[5] == f"{LEADER_CLASS} (6)" and names[9] == f"{DROID_CLASS} (10)"
    assert entries[:5] == [f"{LEADER_CLASS} (1)"] + [f"{DROID_CLASS} ({m})" for m in range(1, 5)]
    assert entries[5:] == [f"{LEADER_CLASS} (2)"] + [f"{DROID_CLASS} ({m})" for m in range(5, 9)]


def test_leaders_teammates_in_the_three_lineups():
    both = team_classes(["sample_team", "sample_team"], 5)
    assert mates_of(both, 0) == [1, 2, 3]  # reports its own droid 4
    assert mates_of(both, 5) == [4, 6, 7]  # reports its droids 8 and 9, never robot 4
    pal_first = team_classes(["pal", "sample_team"], 5)
    assert mates_of(pal_first, 5) == []  # a unique leader class: none of its droids is recognised
    assert mates_of(pal_first, 0) == [1, 2, 3, 4]  # PAL robots (one class, listed first) are fine
    sample_first = team_classes(["sample_team", "pal"], 5)
    assert mates_of(sample_first, 0) == [1, 2, 3]
