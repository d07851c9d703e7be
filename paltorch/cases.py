"""How the cases of a run share one batch: case ``c`` owns battles ``[c * reps, (c + 1) * reps)``.

Each battle's random streams are keyed by a battle id derived from its case's name and its
replication index, never from its position in the batch. A case therefore plays exactly the same
battles alone (a multirun job) as inside ``experiment=paper`` (DESIGN §7, batch independence), and
different cases get independent streams.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import torch

from paltorch.arena.rng import hash_words
from paltorch.config import STUDY_OF_OPPONENT, CaseSettings
from paltorch.pal.models import resolve_spec, robot_labels
from paltorch.pal.personality import ROLES


def case_battle_ids(case: CaseSettings | str, replications: int) -> torch.Tensor:
    """``[reps]`` int64 battle ids: a hash of (crc32 of the case name, replication); ``case``: a case or its name."""
    key = zlib.crc32((case if isinstance(case, str) else case.name).encode())
    return hash_words(key, torch.arange(replications, dtype=torch.int64))


@dataclass
class CaseBatch:
    """The layout of ``cases`` x ``replications`` battles in one batch."""

    cases: list[CaseSettings]
    replications: int

    @property
    def num_battles(self) -> int:
        return len(self.cases) * self.replications

    def battles(self, index: int) -> slice:
        """The batch slice of case ``index``."""
        return slice(index * self.replications, (index + 1) * self.replications)

    def battle_ids(self) -> torch.Tensor:
        """``[B]`` battle ids of the whole batch."""
        return torch.cat([case_battle_ids(c, self.replications) for c in self.cases])

    def opponents(self) -> list[str]:
        """``B`` opponent kinds."""
        return [c.opponent for c in self.cases for _ in range(self.replications)]

    def personalities(self, team: int = 0) -> dict[str, list]:
        """role -> ``B`` personality specs of ``team`` (0: the PAL team; 1: the opponent, used by a
        learning one)."""
        return {role: [c.specs(team)[role] for c in self.cases for _ in range(self.replications)] for role in ROLES}


def case_from_info(info: dict) -> CaseSettings:
    """The case of a ``case.json``, each role's spec one vector per robot (its ``teams``; a
    ``case.json`` written before per-robot teams gives the names). Its ``name`` is the vectors';
    ``info["name"]`` is the case's own."""
    teams = info.get("teams")
    if not teams:
        return CaseSettings(info["opponent"], *(info[r] for r in ROLES))
    specs = {}
    for t, prefix in ((0, ""), (1, "opponent_")):
        agents = teams[t].get("agents") or {}
        for role in ROLES:
            if role in agents:
                specs[prefix + role] = [list(robot["A"]) for robot in agents[role]]
    return CaseSettings(info["opponent"], **specs)


def case_info(case: CaseSettings, robots_per_team: int = 5, catalog=None, tallies=None) -> dict:
    """The case's identity, as written to ``case.json``: its name, opponent, the label of each role
    of the PAL team, and ``teams``: every robot's personality (label and vector ``A``) per role, for
    both teams (the static opponent is scripted: no agents). ``tallies``: the information model."""
    teams = []
    for team in (0, 1):
        if team == 1 and case.opponent == "static":
            teams.append({"program": "sampleteam.MyFirstTeam", "agents": None})
            continue
        roles = {}
        for role, spec in case.specs(team).items():
            vectors = resolve_spec(role, spec, robots_per_team, catalog)
            labels = robot_labels(spec, robots_per_team)
            roles[role] = [{"personality": n, "A": list(v)} for n, v in zip(labels, vectors, strict=True)]
        teams.append({"program": "pal", "agents": roles})
    info = {
        "name": case.name,
        "opponent": case.opponent,
        **{role: case.label(role) for role in ROLES},
        "opponent_personalities": {role: case.label(f"opponent_{role}") for role in ROLES},
        "study": STUDY_OF_OPPONENT[case.opponent],
        "varied_role": case.varied_role,
        "table6_case": case.table6_case,
        "teams": teams,
    }
    if tallies is not None:
        info["tallies"] = {role: [list(row) for row in rows] for role, rows in tallies.items()}
    return info
