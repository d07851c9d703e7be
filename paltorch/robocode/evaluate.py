"""The two comparisons of a PAL team in real Robocode with paltorch (``scripts/robocode_eval.py``,
``scripts/robocode_learn.py``).

- ``evaluate``: a run's learned tables, played greedily in both systems: per round, the team ED of
  both teams, the decided turn and the winner.
- ``learn``: the paper's own system rebuilt: the same Java robots learning from empty tables in real
  Robocode, R replications (one battle each, as the paper ran them) x M rounds, against the same case
  learning in paltorch; per replication and round, the team ED.

The real battles run in ``jobs`` JVMs at a time (one battle each; Robocode's ``-DRANDOMSEED`` is the
battle's seed). The PAL team is listed first (team 0); its opponent is ``sampleteam.MyFirstTeam``
(Study I) or a second copy of the exported team, which then plays the case's team 1 (Study II).
"""

from __future__ import annotations

import math
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from paltorch.robocode.battle import play_battle
from paltorch.robocode.compare import compare_rates, compare_samples
from paltorch.robocode.export import CaseTables, export_case
from paltorch.robocode.paltorch_side import case_config, play_case
from paltorch.robocode.results import BattleResult

STATIC_OPPONENT = "sampleteam.MyFirstTeam"


def _opponent(ct: CaseTables, team: str) -> str:
    return team if len(ct.pal_teams) == 2 else STATIC_OPPONENT


def play_real(ct: CaseTables, learn: bool, battles: list[tuple[int, int]], jobs: int, seed: int = 0):
    """Exports the case (greedy, or learning) and plays ``battles`` = [(rounds, seed), ...] in real
    Robocode, ``jobs`` at a time; the ``BattleResult`` of each, the export's info, and the seconds."""
    with tempfile.TemporaryDirectory(prefix="paljar.") as tmp:
        info = export_case(ct, Path(tmp) / "pal_team.jar", learn=learn, seed=seed)
        selected = [info.team, _opponent(ct, info.team)]
        start = time.monotonic()

        def one(battle: tuple[int, int]) -> BattleResult:
            rounds, battle_seed = battle
            return play_battle(selected, rounds, battle_seed, jars=[info.jar], timeout_s=60.0 + 30.0 * rounds)

        with ThreadPoolExecutor(max(1, jobs)) as pool:
            results = list(pool.map(one, battles))
    return results, info, time.monotonic() - start


def real_rounds(results: list[BattleResult]) -> dict:
    """Per battle lists of the rounds' team ED (team 0, team 1), decided turn and winner (0 / 1 the
    team, -1 a draw) and whether a robot skipped a turn or printed an error in the round
    (``troubled``); the robots' skipped turns and error lines."""
    return {
        "team_ed": [[r.team_ed[0] for r in b.rounds] for b in results],
        "opponent_ed": [[r.team_ed[1] for r in b.rounds] for b in results],
        "decided_turn": [[r.decided_turn for r in b.rounds] for b in results],
        "winner": [[r.winner for r in b.rounds] for b in results],
        "troubled": [[bool(r.troubled) for r in b.rounds] for b in results],
        "troubled_rounds": int(sum(bool(r.troubled) for b in results for r in b.rounds)),
        "skipped_turns": int(sum(b.skipped_turns for b in results)),
        "errors": {name: list(lines) for b in results for name, lines in b.errors.items()},
        "data_files_read": all(
            "PAL loaded" in robot.output for b in results for robot in b.robots if robot.name.startswith("paltorch.")
        ),
        "turns": int(sum(b.total_turns for b in results)),
        "in_rounds_s": float(sum(b.in_rounds_s for b in results)),
        "battle_s": float(sum(b.battle_s for b in results)),
    }


def _paltorch_rounds(pr) -> dict:
    """``PaltorchRounds`` as lists per battle, winners as in ``real_rounds`` (0 / 1 the team, -1 a draw)."""
    winner = np.where(pr.winner == 0, -1, pr.winner - 1)
    return {
        "team_ed": pr.team_ed[:, :, 0].tolist(),
        "opponent_ed": pr.team_ed[:, :, 1].tolist(),
        "decided_turn": pr.decided_turn.tolist(),
        "winner": winner.tolist(),
        "battle_turns": int(pr.battle_turns),
        "seconds": float(pr.seconds),
    }


def evaluate(ct: CaseTables, cfg, rounds: int, battles: int = 25, seed: int = 0, jobs: int = 2) -> dict:
    """Greedy play of ``ct``'s tables: ``rounds`` real rounds (split over ``jobs`` battles) and at least
    as many paltorch rounds (``battles`` battles); the samples and their tests (``compare``)."""
    per_job = [rounds // jobs + (1 if k < rounds % jobs else 0) for k in range(jobs)]
    plan = [(n, seed + k + 1) for k, n in enumerate(per_job) if n > 0]
    results, info, real_s = play_real(ct, False, plan, jobs, seed)
    real = real_rounds(results)
    real["seconds"] = real_s
    pal_cfg = case_config(cfg, ct.case["name"], battles, math.ceil(rounds / battles), seed, greedy=True)
    pal = _paltorch_rounds(play_case(pal_cfg, ct.tables))
    # one list of rounds per side (greedy tables: the rounds are alike); a real round in which a robot
    # skipped turns or failed (Robocode stops a robot after 30 skipped turns in a row) is left out
    troubled = [v for row in real.pop("troubled") for v in row]
    for key in ("team_ed", "opponent_ed", "decided_turn", "winner"):
        flat = [v for row in real[key] for v in row]
        real[key] = [v for v, bad in zip(flat, troubled, strict=True) if not bad]
        pal[key] = [v for row in pal[key] for v in row]
    tests = [
        compare_samples("team_ed", real["team_ed"], pal["team_ed"]).as_dict(),
        compare_samples("opponent_ed", real["opponent_ed"], pal["opponent_ed"]).as_dict(),
        compare_samples("decided_turn", real["decided_turn"], pal["decided_turn"]).as_dict(),
        compare_rates("win_rate", np.equal(real["winner"], 0), np.equal(pal["winner"], 0)).as_dict(),
    ]
    return {
        "case": ct.case["name"], "replication": ct.replication, "team": info.team, "rounds": rounds,
        "real": real, "paltorch": pal, "tests": tests,
        "passed": tests[0]["passed"],  # the criterion: KS and Welch on the PAL team's ED
    }  # fmt: skip


def _window_tests(name: str, real: np.ndarray, pal: np.ndarray, lo: int, hi: int) -> list[dict]:
    """Rounds ``lo .. hi - 1`` of ``[R, M]`` team EDs: KS and Welch on the pooled rounds, and Welch on
    the replications' means (the independent units of a learning run)."""
    return [
        compare_samples(f"{name} (rounds)", real[:, lo:hi], pal[:, lo:hi]).as_dict(),
        compare_samples(f"{name} (replication means)", real[:, lo:hi].mean(1), pal[:, lo:hi].mean(1)).as_dict(),
    ]


def learn(ct: CaseTables, cfg, replications: int, rounds: int, seed: int = 0, jobs: int = 2, window: int = 40) -> dict:
    """The paper's system rebuilt: ``replications`` real battles of ``rounds`` rounds, the robots learning
    from ``ct``'s (empty) tables, against the same case learning in paltorch (``replications`` battles);
    the per-replication, per-round team EDs and the tests of the first and last ``window`` rounds."""
    plan = [(rounds, seed + k + 1) for k in range(replications)]
    results, info, real_s = play_real(ct, True, plan, jobs, seed)
    real = real_rounds(results)
    real["seconds"] = real_s
    pal_cfg = case_config(cfg, ct.case["name"], replications, rounds, seed, greedy=False)
    pal = _paltorch_rounds(play_case(pal_cfg, None))
    w = min(window, rounds)
    r_ed, p_ed = np.asarray(real["team_ed"]), np.asarray(pal["team_ed"])  # [R, M]
    tests = [
        *_window_tests(f"first {w}", r_ed, p_ed, 0, w),
        *_window_tests(f"last {w}", r_ed, p_ed, rounds - w, rounds),
        compare_samples("all rounds", r_ed, p_ed).as_dict(),
        compare_samples(
            "opponent, all rounds", np.asarray(real["opponent_ed"]), np.asarray(pal["opponent_ed"])
        ).as_dict(),
        compare_rates("win_rate", np.equal(real["winner"], 0), np.equal(pal["winner"], 0)).as_dict(),
    ]
    return {
        "case": ct.case["name"], "team": info.team, "replications": replications, "rounds": rounds,
        "real": real, "paltorch": pal, "tests": tests,
        "passed": all(t["passed"] for t in tests[:4]),  # first and last window: pooled rounds and means
    }  # fmt: skip
