"""paltorch's side of a comparison with real Robocode: one case of a run, B battles, given tables.

``play_case`` builds the run's env, policy and learner for one case (``training._build_run``), puts
the exported tables into every battle, and plays whole rounds with the fused loop: greedily
(``epsilon = 0``, ``alpha = 0``: the tables do not change) for ``scripts/robocode_eval.py``, or
learning from empty tables with the case's own learner for ``scripts/robocode_learn.py``. Rounds are
played as Robocode plays them: no truncation (``arena.max_round_turns``) and no tail (the metric is
taken at the decisive turn either way).
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np
import torch

from paltorch.cases import CaseBatch
from paltorch.config import ConfigError, TrainConfig
from paltorch.robots.programs import ROLES


@dataclass(frozen=True)
class PaltorchRounds:
    """Per battle and round: ``team_ed [B, M, 2]``, ``decided_turn [B, M]``, ``winner [B, M]`` (0 draw,
    1 / 2 the team), and the battle-turns played with the seconds they took."""

    team_ed: np.ndarray
    decided_turn: np.ndarray
    winner: np.ndarray
    battle_turns: int
    seconds: float


def case_config(cfg: TrainConfig, case_name: str, battles: int, rounds: int, seed: int, greedy: bool) -> TrainConfig:
    """The run config of ``cfg`` reduced to its case ``case_name``, ``battles`` replications of
    ``rounds`` rounds, untruncated rounds on the compiled engine, and (``greedy``) a greedy, frozen learner."""
    cases = {c.name: c for c in cfg.cases()}
    if case_name not in cases:
        raise ConfigError(f"case {case_name!r} is not in the config (one of {', '.join(cases)})")
    out = copy.deepcopy(cfg)
    out.experiment = dataclasses.replace(
        out.experiment, cases=[cases[case_name]], teams=[], replications=battles, rounds=rounds, name="robocode"
    )
    out.arena = dataclasses.replace(out.arena, max_round_turns=None, round_tail_turns=0, backend="numba", device="cpu")
    if greedy:
        out.learner = dataclasses.replace(out.learner, epsilon=0.0, alpha=0.0)
    out.seed = seed
    return out


def play_case(cfg: TrainConfig, tables: dict[str, np.ndarray] | None) -> PaltorchRounds:
    """Plays ``cfg`` (one case, from ``case_config``) with every battle starting from ``tables``
    (role -> ``[T, R, S, A]``; None: empty tables) until every battle has played its rounds."""
    import time

    from paltorch.compiled.threads import set_threads
    from paltorch.loops import make_loop
    from paltorch.training import _build_run

    (case,) = cfg.cases()
    batch = CaseBatch([case], cfg.experiment.replications)
    set_threads(torch.get_num_threads())
    env, policy, learner, rec = _build_run(cfg, batch)
    if tables is not None:
        for role in ROLES:
            target = learner.tables.tables[role]  # [B, T, R, S, A]
            with torch.no_grad():
                target.copy_(torch.as_tensor(tables[role], dtype=target.dtype).expand_as(target))
    td = env.reset()
    loop = make_loop("fused", env, policy, learner, rec, td)
    turns = 0
    start = time.monotonic()
    with torch.no_grad():
        while bool(rec.active.any()):
            played, _ = loop.play()
            turns += played
    seconds = time.monotonic() - start
    return PaltorchRounds(
        rec.team_ed.numpy().copy(), rec.decided_turn.numpy().copy(), rec.winner.numpy().copy(), turns, seconds
    )


def run_config(case_dir) -> TrainConfig:
    """The config a case folder's run was made with (its checkpoint's, with later keys at their defaults)."""
    from pathlib import Path

    from paltorch.outputs import CHECKPOINT_FILE, CheckpointError, load_checkpoint
    from paltorch.training import _comparable, _with_defaults

    case_dir = Path(case_dir)
    run_dir = case_dir if (case_dir / CHECKPOINT_FILE).is_file() else case_dir.parent
    try:
        state = load_checkpoint(run_dir)
    except (CheckpointError, FileNotFoundError) as exc:
        raise ConfigError(f"{run_dir}: no usable {CHECKPOINT_FILE} ({exc})") from None
    return TrainConfig.from_dict(_with_defaults(state["config"], _comparable(TrainConfig())))
