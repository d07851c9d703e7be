"""Robocode 1.9.3.9's robot names and ``isTeammate``, which the sample team relies on.

``Battle.createPeers`` names robot k of class c ``"c (k+1)"`` when c occurs more than once in the
battle (else plain ``"c"``), but fills each team's member list with ``"c (m)"``, m the robot's
occurrence count of c in battle order; a robot's teammates are its team's list minus its own name,
and ``TeamRobotProxy.isTeammate(name)`` compares exact strings. So a robot is recognised by its
teammates only if every robot before it in the battle is of its class, and it can be taken for
another team's member. MyFirstLeader trusts ``isTeammate`` to decide whom to report: in
MyFirstTeam vs MyFirstTeam, leader a reports its own droid 4 as an enemy, leader b its droids 8 and
9, and leader b never reports robot 4. (Read from the 1.9.3.9 bytecode and confirmed in real
battles with spy robots.)
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

PAL_CLASS = "paltorch.PalRobot"
LEADER_CLASS = "sampleteam.MyFirstLeader"
DROID_CLASS = "sampleteam.MyFirstDroid"


def robot_names(classes: Sequence[str]) -> tuple[list[str], list[str]]:
    """Each robot's name and its entry in its team's member list (battle order)."""
    total = Counter(classes)
    seen: Counter[str] = Counter()
    names, entries = [], []
    for k, c in enumerate(classes):
        seen[c] += 1
        entries.append(f"{c} ({seen[c]})")
        names.append(f"{c} ({k + 1})" if total[c] > 1 else c)
    return names, entries


def believed_teammates(classes: Sequence[str], team: Sequence[int]) -> list[list[bool]]:
    """``[N][N]``: robot i's ``isTeammate(name of j)`` (j != i) in a battle of these classes and teams."""
    names, entries = robot_names(classes)
    n = len(classes)
    out = []
    for i in range(n):
        members = {entries[k] for k in range(n) if team[k] == team[i]}
        mates = members - {names[i]}
        out.append([j != i and (names[j] in mates or names[j] == names[i]) for j in range(n)])
    return out


def team_classes(kinds: Sequence[str], robots_per_team: int) -> list[str]:
    """Classes in battle order for one program kind per team (``"pal"`` or ``"sample_team"``)."""
    out: list[str] = []
    for kind in kinds:
        if kind == "sample_team":
            out += [LEADER_CLASS] + [DROID_CLASS] * (robots_per_team - 1)
        else:
            out += [PAL_CLASS] * robots_per_team
    return out
