"""What one real Robocode battle returns (``PalBattle``'s JSON, DESIGN §3.7 for the ED).

Robots are listed team 0's first, then team 1's, each team's leader first. A team is a contestant: a
team, or a robot in no team. Robocode names the instances of a class that appears more than once with
a suffix numbered over the whole battle (``sampleteam.MyFirstDroid (2)`` ... ``(5)``, then ``(7)`` ...
in the second team), and a jar's robots with their version (``probe.Leader 1.0 (6)``).
"""

from __future__ import annotations

from dataclasses import dataclass

ROBOCODE_STOP = "has not performed any actions in a reasonable amount of time"  # RobotPeer.checkSkippedTurn


@dataclass(frozen=True)
class RobotRound:
    """One robot in one round."""

    name: str
    team: int
    energy_start: float  # in the round's first snapshot (200 for a team leader, 120 for a droid, else 100)
    energy_final: float  # at the decided turn if alive then, else 0
    turns_fought: int  # the turn it died if it died by the decided turn, else the decided turn
    ed: float  # (energy_final - energy_start) / max(turns_fought, 1)


@dataclass(frozen=True)
class RoundResult:
    """One round: ``decided_turn`` is the first turn at which the living robots all belong to one team, or
    none is alive (-1: the round ended before, an aborted battle); ``winner`` that team (-1: a draw)."""

    round: int
    decided_turn: int
    winner: int
    turns: int  # RoundEndedEvent.getTurns(): the round's turns, with the ones after the decided turn
    robots: tuple[RobotRound, ...]
    team_ed: tuple[float, ...]  # per team, the mean of its robots' ed
    troubled: tuple[int, ...] = ()  # robots (positions in ``robots``) with a skipped turn or an error line this round


@dataclass(frozen=True)
class RobotLog:
    """One robot over the battle: its skipped turns, the lines of its output that show an error or an
    exception (stack lines too), and its output (Robocode's "SYSTEM:" lines with it), cut to a few KB."""

    index: int
    name: str
    team: int
    team_name: str | None
    skipped_turns: int
    errors: tuple[str, ...]
    output_chars: int  # before the cut
    output: str


@dataclass(frozen=True)
class BattleResult:
    """One battle. Times in seconds: ``battle_s`` from BattleStarted to BattleCompleted, ``in_rounds_s`` the
    sum of RoundStarted to RoundEnded, ``engine_s`` the engine's start and robot lookup, ``process_s`` the
    whole JVM; ``total_turns`` the sum of the rounds' ``turns``."""

    selected: tuple[str, ...]
    seed: int
    field: tuple[int, int]
    rounds: tuple[RoundResult, ...]
    robots: tuple[RobotLog, ...]
    engine_s: float
    battle_s: float
    in_rounds_s: float
    process_s: float
    total_turns: int
    scores: tuple[dict, ...]  # Robocode's own ranking: name, rank, score, firsts
    battle_errors: tuple[str, ...]

    @property
    def skipped_turns(self) -> int:
        """Skipped turns of all robots."""
        return sum(r.skipped_turns for r in self.robots)

    @property
    def errors(self) -> dict[str, tuple[str, ...]]:
        """The error lines of each robot that has some."""
        return {r.name: r.errors for r in self.robots if r.errors}

    @property
    def failures(self) -> dict[str, tuple[str, ...]]:
        """``errors`` without Robocode's line for a robot it stopped for a round (``ROBOCODE_STOP``): about
        one round in 1,000 here, on an idle machine too, a robot does not act for 30 turns and Robocode
        stops it, also when the robot has nothing to do with it (docs/robocode.md)."""
        out = {}
        for r in self.robots:
            lines = tuple(line for line in r.errors if ROBOCODE_STOP not in line)
            if lines:
                out[r.name] = lines
        return out


def battle_result(record: dict, selected: tuple[str, ...], seed: int, process_s: float) -> BattleResult:
    """The ``BattleResult`` of one PalBattle JSON object."""
    rounds = tuple(
        RoundResult(r["round"], r["decided_turn"], r["winner"], r["turns"],
                    tuple(RobotRound(**robot) for robot in r["robots"]), tuple(r["team_ed"]), tuple(r["troubled"]))
        for r in record["rounds"]
    )  # fmt: skip
    robots = tuple(
        RobotLog(r["index"], r["name"], r["team"], r["team_name"], r["skipped_turns"], tuple(r["errors"]),
                 r["output_chars"], r["output"])
        for r in record["robots"]
    )  # fmt: skip
    return BattleResult(
        selected, seed, tuple(record["field"]), rounds, robots, record["engine_s"], record["battle_s"],
        record["in_rounds_s"], process_s, record["total_turns"], tuple(record["scores"]), tuple(record["battle_errors"]),
    )  # fmt: skip
