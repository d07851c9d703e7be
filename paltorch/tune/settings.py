"""The typed configuration of a search (``conf/tuning.yaml`` and the ``tune`` group).

``TuneConfig`` is the training config (``TrainConfig``, everything ``scripts/train.py`` takes: the
base case or experiment every trial starts from) plus ``tune``. Nothing here imports hydra.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from paltorch.config import TrainConfig

PAPER_STUDY2_RANGE = (-0.20, -0.08)  # point/turn: the paper's Study II energy derivatives (docs/reproduction.md)


@dataclass
class RerunSettings:
    """The winner's-curse re-run: the best ``top`` trials and the baselines on a fresh seed."""

    top: int = 3  # re-run the best this many trials (0: no re-run)
    seed: int | None = None  # the fresh seed; None: seed + 1 (the search plays ``seed`` only)
    replications: int | None = None  # battles per case; None: experiment.replications
    rounds: int | None = (
        None  # rounds per battle; None: experiment.rounds (e.g. the paper's 1500 after a shorter search)
    )
    baselines: list[Any] = field(default_factory=lambda: [{}])  # each a mapping of space keys to values;
    # {}: the base case with no personality in the PAL team and the base tactics and learner


@dataclass
class TuneSettings:
    """A study (``conf/tune``): the search space, the objectives, the sampler and the storage."""

    name: str = "roles"  # the preset's name (the run folder is tune-<name>)
    space: dict[str, Any] = field(default_factory=dict)  # key -> a list (categorical) or {low, high[, step, log]}
    objectives: list[str] = field(default_factory=lambda: ["team_ed"])  # paltorch.tune.objectives.OBJECTIVES
    target: list[float] = field(default_factory=lambda: list(PAPER_STUDY2_RANGE))  # ed_gap's [low, high]
    trials: int = 20  # trials of the study (the total, over every process that shares it)
    batch: int = 8  # trials asked at once and played as the battles of one batch (k trials x r replications)
    sampler: str = "tpe"  # tpe, random, grid, nsgaii, gp
    startup_trials: int = 8  # tpe / gp: random trials before the model is used
    storage: str | None = None  # None: study.db (SQLite) in the run folder; journal: study.journal there; an RDB URL
    study_name: str = "paltorch"  # the study's name in the storage
    worker: int = 0  # a label only: gives multirun jobs that share one study (-m tune.worker=0,1,2) their own number
    rerun: RerunSettings = field(default_factory=RerunSettings)


@dataclass
class TuneConfig(TrainConfig):
    """The training config of the trials' base, and the study."""

    tune: TuneSettings = field(default_factory=TuneSettings)
