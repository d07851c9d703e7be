"""A Robocode-like battle runner for scripted and PAL teams.

    python scripts/battle.py team_a=sample_team team_b=sample_team rounds=300 battles=10 out=results.json

Keys (``key=value``): ``team_a``, ``team_b`` (``sample_team``: the MyFirstTeam port; ``random``: PAL
robots choosing uniformly random actions), ``rounds`` per battle, ``battles`` (run together as one
batch), ``seed``, ``out`` (JSON file: every round's decisive turn and winner), ``threads``,
``robocode_names`` (``true``: the sample team's leaders know their teammates by Robocode 1.9.3.9's
robot names, as in real Robocode, see ``paltorch/robots/names.py``; ``false``: by the true teams).
Prints a results table like Robocode's. Exit status 2 on bad input.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from paltorch.arena.config import BACKENDS  # noqa: E402
from paltorch.compiled.threads import set_threads  # noqa: E402
from paltorch.robots.match import TEAMS, MatchResult, play  # noqa: E402

DEFAULTS = {
    "team_a": "sample_team",
    "team_b": "sample_team",
    "rounds": "10",
    "battles": "1",
    "seed": "0",
    "out": "",
    "robocode_names": "true",
    "threads": "1",
    "backend": "numba",
}
INTEGER_KEYS = ("rounds", "battles", "seed", "threads")


def parse(argv: list[str]) -> dict[str, str | int]:
    """``key=value`` overrides of ``DEFAULTS``; ``ValueError`` names a bad key or value."""
    values: dict[str, str | int] = dict(DEFAULTS)
    for arg in argv:
        key, sep, value = arg.partition("=")
        if not sep or key not in DEFAULTS:
            raise ValueError(f"unknown argument {arg!r}; use key=value with keys {sorted(DEFAULTS)}")
        values[key] = value
    for key in INTEGER_KEYS:
        try:
            values[key] = int(values[key])
        except ValueError:
            raise ValueError(f"{key} must be an integer, got {values[key]!r}") from None
    for key in ("team_a", "team_b"):
        if values[key] not in TEAMS:
            raise ValueError(f"{key} must be one of {list(TEAMS)}, got {values[key]!r}")
    flag = str(values["robocode_names"]).lower()
    if flag not in ("true", "false"):
        raise ValueError(f"robocode_names must be true or false, got {values['robocode_names']!r}")
    values["robocode_names"] = flag == "true"
    if values["threads"] < 1:
        raise ValueError(f"threads must be >= 1, got {values['threads']}")
    if values["backend"] not in BACKENDS:
        raise ValueError(f"backend must be one of {list(BACKENDS)}, got {values['backend']!r}")
    return values


def summary(result: MatchResult) -> dict:
    """Decisive-turn statistics of all rounds."""
    turns = sorted(row["decided_turn"] for row in result.rounds)
    deciles = statistics.quantiles(turns, n=10) if len(turns) > 1 else [turns[0]] * 9
    return {
        "rounds": len(turns), "mean": statistics.mean(turns), "median": statistics.median(turns),
        "p10": deciles[0], "p90": deciles[-1], "std": statistics.stdev(turns) if len(turns) > 1 else 0.0,
    }  # fmt: skip


def table(result: MatchResult, names: tuple[str, str]) -> str:
    """Robocode-style results: one line per team."""
    n = len(result.rounds)
    lines = [
        f"{'Team':<18}{'1sts':>7}{'Draws':>7}{'Survivors/round':>17}{'Bullet dmg':>12}{'Shots':>8}{'Hit rate':>10}"
    ]
    for i, label in enumerate(("a", "b")):
        rate = result.hits[i] / result.shots[i] if result.shots[i] else 0.0
        lines.append(
            f"{label + ': ' + names[i]:<18}{result.rounds_won[i]:>7}{result.draws:>7}"
            f"{result.survivors[i] / n:>17.2f}{result.bullet_damage[i]:>12.1f}{result.shots[i]:>8}{rate:>10.1%}"
        )
    s = summary(result)
    lines.append(
        f"decided turn: mean {s['mean']:.1f}, median {s['median']:.1f}, p10 {s['p10']:.1f}, p90 {s['p90']:.1f} "
        f"over {s['rounds']} rounds"
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    try:
        args = parse(sys.argv[1:] if argv is None else argv)
    except ValueError as err:
        print(f"battle.py: {err}", file=sys.stderr)
        return 2
    torch.set_num_threads(args["threads"])
    set_threads(args["threads"])
    t0 = time.perf_counter()
    try:
        result = play(
            args["team_a"], args["team_b"], rounds=args["rounds"], battles=args["battles"], seed=args["seed"],
            robocode_names=args["robocode_names"], backend=args["backend"],
        )  # fmt: skip
    except ValueError as err:
        print(f"battle.py: {err}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - t0
    print(table(result, (args["team_a"], args["team_b"])))
    print(f"{result.turns:,} battle-turns in {wall:.1f} s ({result.turns / wall:,.0f} battle-turns/s)")
    if args["out"]:
        doc = {
            "engine": "paltorch", "team_a": args["team_a"], "team_b": args["team_b"], "seed": args["seed"],
            "robocode_names": args["robocode_names"], "backend": args["backend"],
            "summary": summary(result), "rounds": result.rounds,
        }  # fmt: skip
        Path(args["out"]).write_text(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
