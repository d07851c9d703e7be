"""The typed configuration of a training run, as plain dataclasses (DESIGN §5).

These are the schemas of the Hydra groups in ``conf/`` (``paltorch.config_store`` registers them),
but nothing here imports hydra: ``paltorch.training.run`` takes a ``TrainConfig`` built by Hydra,
by hand, or by ``TrainConfig.from_dict``. ``validate`` checks every value and raises
``ConfigError`` with a one-line message that names the key and what is allowed.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any

from paltorch.arena.config import BACKENDS, check_engine, default_backend
from paltorch.arena.constants import (
    DEFAULT_BATTLEFIELD_HEIGHT,
    DEFAULT_BATTLEFIELD_WIDTH,
    DEFAULT_GUN_COOLING_RATE,
    DEFAULT_INACTIVITY_TIME,
    MAX_BATTLEFIELD_SIZE,
    MIN_BATTLEFIELD_SIZE,
)
from paltorch.loops import check_loop
from paltorch.metrics.energy_derivative import EPOCH_ROUNDS
from paltorch.pal.personality import ADJUSTMENTS, PERSONALITIES, ROLES
from paltorch.robots.tactics import Tactics

OPPONENTS = ("static", "learning")  # Study I: MyFirstTeam; Study II: the same PAL learner, personality none
STUDY_OF_OPPONENT = {"static": "I", "learning": "II"}
DTYPES = ("float64", "float32")
PAPER_REPLICATIONS = 25  # paper/pal2014.yaml battle.replications
PAPER_ROUNDS = 1500  # paper/pal2014.yaml battle.rounds


class ConfigError(ValueError):
    """A bad configuration value; the message is one line naming the key and the allowed values."""


@dataclass
class ArenaSettings:
    """The battlefield and the engine (``conf/arena``)."""

    width: int = DEFAULT_BATTLEFIELD_WIDTH  # px, Robocode default 800
    height: int = DEFAULT_BATTLEFIELD_HEIGHT  # px, Robocode default 600
    robots_per_team: int = 5  # the paper's teams of five
    gun_cooling_rate: float = DEFAULT_GUN_COOLING_RATE  # heat per turn
    inactivity_time: int = DEFAULT_INACTIVITY_TIME  # turns before the inactivity zap
    round_tail_turns: int = 0  # [A] turns played after the decisive turn (Robocode plays 150)
    max_round_turns: int | None = None  # truncate a round after this many turns (None: never)
    dtype: str = "float64"  # float64 (trace-exact) or float32
    device: str = "cpu"  # torch device
    robocode_names: bool = True  # the static opponent uses Robocode 1.9.3.9's robot names
    backend: str | None = None  # engine: numba (compiled, CPU), torch (batched tensors, CUDA), pymunk; None: numba on CPU


@dataclass
class PersonalitySettings:
    """One role's personality (``conf/personality``, wrapped by ``conf/commander|driver|gunner``)."""

    name: str = "none"  # none, TS, TN, FS or FN


@dataclass
class OpponentSettings:
    """The team the PAL team fights (``conf/opponent``)."""

    name: str = "static"  # static (MyFirstTeam) or learning (PAL learner, personality none)


@dataclass
class LearnerSettings:
    """Eq. 1 tabular Q-learning (``conf/learner``)."""

    alpha: float = 0.1  # [A] learning rate, in [0, 1]
    gamma: float = 0.9  # [A] discount, in [0, 1]
    epsilon: float = 0.1  # [A] exploration rate, in [0, 1]
    reward_adjustment: str = "scale"  # Eq. 3 on negative base rewards: scale (as printed), gains, bonus


def _tactics_settings() -> type:
    """``TacticsSettings``: the fields of ``Tactics`` as a mutable dataclass (one source of truth)."""
    hints = typing.get_type_hints(Tactics)
    specs = [(f.name, hints[f.name], field(default=f.default)) for f in dataclasses.fields(Tactics)]
    cls = dataclasses.make_dataclass("TacticsSettings", specs)
    cls.__doc__ = "The [A] parameters of the robot programs (``conf/tactics``); see ``Tactics``."
    cls.__module__ = __name__
    return cls


TacticsSettings = _tactics_settings()


@dataclass
class CaseSettings:
    """One case of a study: the opponent and the personality of each role of the PAL team."""

    opponent: str = "static"  # static or learning
    commander: str = "none"  # personality of the commanders
    driver: str = "none"  # personality of the drivers
    gunner: str = "none"  # personality of the gunners

    @property
    def name(self) -> str:
        """Readable folder name, e.g. ``static-C_FN-D_none-G_none``."""
        return f"{self.opponent}-C_{self.commander}-D_{self.driver}-G_{self.gunner}"

    @property
    def varied_role(self) -> str | None:
        """The one role with a personality, or None (no personality, or several)."""
        varied = [role for role in ROLES if getattr(self, role) != "none"]
        return varied[0] if len(varied) == 1 else None

    @property
    def table6_case(self) -> int | None:
        """The paper's case number (Table 6), or None for a case the paper did not run."""
        return PAPER_CASES.get((self.opponent, self.varied_role, getattr(self, self.varied_role or "commander")))


# Table 6 (paper/pal2014.yaml `cases`): (opponent, varied role, personality) -> case number.
PAPER_CASES: dict[tuple[str, str | None, str], int] = {
    (opponent, role, name): 1 + 12 * i + 4 * j + k
    for i, opponent in enumerate(OPPONENTS)
    for j, role in enumerate(("commander", "gunner", "driver"))
    for k, name in enumerate(("TS", "TN", "FS", "FN"))
}


@dataclass
class ExperimentSettings:
    """What is run: replications x rounds of one or several cases (``conf/experiment``)."""

    name: str = "single"  # single: the one case composed from opponent/commander/driver/gunner
    replications: int = PAPER_REPLICATIONS  # battles per case, run as one batch
    rounds: int = PAPER_ROUNDS  # rounds per battle
    epoch_rounds: int = EPOCH_ROUNDS  # rounds per epoch of the learning curve
    cases: list[CaseSettings] = field(default_factory=list)  # several cases in one batch; empty: single


@dataclass
class TrainingSettings:
    """How the learner is run (``conf/training``); every loop gives the same numbers."""

    loop: str | None = None  # fused (compiled, numba backend) or torchrl (TorchRL modules); None: fused on numba


@dataclass
class LoggerSettings:
    """Outputs while running (``conf/logger``)."""

    tensorboard: bool = True  # write TensorBoard event files in each case folder
    checkpoint_minutes: float = 5.0  # write a checkpoint this often (and at the end, and on Ctrl-C)
    progress: bool = True  # show a progress bar (rounds done, turns/s, ETA) on stderr
    qtable_images: bool = True  # log Q-table heatmaps to TensorBoard at the end
    battle_clip: bool = True  # log a GIF of one round with the final tables (battle/replay) at the end


@dataclass
class TrainConfig:
    """A whole run (``conf/config.yaml``)."""

    arena: ArenaSettings = field(default_factory=ArenaSettings)
    commander: PersonalitySettings = field(default_factory=PersonalitySettings)
    driver: PersonalitySettings = field(default_factory=PersonalitySettings)
    gunner: PersonalitySettings = field(default_factory=PersonalitySettings)
    opponent: OpponentSettings = field(default_factory=OpponentSettings)
    learner: LearnerSettings = field(default_factory=LearnerSettings)
    training: TrainingSettings = field(default_factory=TrainingSettings)
    tactics: TacticsSettings = field(default_factory=TacticsSettings)  # type: ignore[valid-type]
    experiment: ExperimentSettings = field(default_factory=ExperimentSettings)
    logger: LoggerSettings = field(default_factory=LoggerSettings)
    seed: int = 0  # seed of every random stream
    threads: int | None = None  # threads of torch and of the compiled engine (None: their defaults)
    resume: Any = False  # false, true (continue the run in the output folder) or a run folder
    out_dir: str = "outputs/run"  # where the run writes (train.py sets Hydra's output folder)
    run_name: str = "run"  # name of the run folder (conf/config.yaml derives it from the case)
    output_root: str = "outputs"  # parent folder of single runs and experiments (Hydra's run.dir)
    multirun_root: str = "multirun"  # parent folder of multirun sweeps (Hydra's sweep.dir)

    def cases(self) -> list[CaseSettings]:
        """The cases of the run, in batch order."""
        if self.experiment.cases:
            return list(self.experiment.cases)
        return [CaseSettings(self.opponent.name, self.commander.name, self.driver.name, self.gunner.name)]

    @classmethod
    def from_dict(cls, values: dict) -> TrainConfig:
        """Builds from nested mappings (e.g. a resolved Hydra config), rejecting unknown keys."""
        return _build(cls, values, "")


def _build(cls: type, values, prefix: str):
    if not isinstance(values, dict):
        raise ConfigError(f"{prefix.rstrip('.') or 'config'} must be a mapping, got {values!r}")
    hints = typing.get_type_hints(cls)
    allowed = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(values) - set(allowed))
    if unknown:
        raise ConfigError(f"unknown key(s) {[prefix + k for k in unknown]}; allowed: {allowed}")
    kwargs = {}
    for name, value in values.items():
        kind = hints[name]
        if dataclasses.is_dataclass(kind):
            value = _build(kind, value, f"{prefix}{name}.")
        elif name == "cases" and cls is ExperimentSettings:
            value = [_build(CaseSettings, v, f"{prefix}cases[{i}].") for i, v in enumerate(value or [])]
        kwargs[name] = value
    return cls(**kwargs)


def _integer(key: str, value, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigError(f"{key} must be an integer >= {low}, got {value!r}")


def _choice(key: str, value, allowed) -> None:
    if value not in allowed:
        raise ConfigError(f"{key} must be one of {list(allowed)}, got {value!r}")


def _unit(key: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
        raise ConfigError(f"{key} must be a number in [0, 1], got {value!r}")


def validate(cfg: TrainConfig) -> TrainConfig:
    """Checks every value of ``cfg``; raises ``ConfigError`` naming the first bad key."""
    a = cfg.arena
    for key in ("width", "height"):
        value = getattr(a, key)
        if (
            isinstance(value, bool)
            or not isinstance(value, int)
            or not MIN_BATTLEFIELD_SIZE <= value <= MAX_BATTLEFIELD_SIZE
        ):
            raise ConfigError(
                f"arena.{key} must be an integer in [{MIN_BATTLEFIELD_SIZE}, {MAX_BATTLEFIELD_SIZE}] px, got {value!r}"
            )
    _integer("arena.robots_per_team", a.robots_per_team, 1)
    _integer("arena.inactivity_time", a.inactivity_time, 0)
    _integer("arena.round_tail_turns", a.round_tail_turns, 0)
    if a.max_round_turns is not None:
        _integer("arena.max_round_turns", a.max_round_turns, 1)
    if (
        isinstance(a.gun_cooling_rate, bool)
        or not isinstance(a.gun_cooling_rate, (int, float))
        or a.gun_cooling_rate <= 0
    ):
        raise ConfigError(f"arena.gun_cooling_rate must be a number > 0, got {a.gun_cooling_rate!r}")
    _choice("arena.dtype", a.dtype, DTYPES)
    if a.backend is not None:
        _choice("arena.backend", a.backend, BACKENDS)
    try:
        check_engine(a.backend or default_backend(a.device), a.device, a.dtype)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    try:
        check_loop(cfg.training.loop, a.backend or default_backend(a.device))
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    for role in ROLES:
        _choice(role, getattr(cfg, role).name, PERSONALITIES)
    _choice("opponent", cfg.opponent.name, OPPONENTS)
    for key in ("alpha", "gamma", "epsilon"):
        _unit(f"learner.{key}", getattr(cfg.learner, key))
    _choice("learner.reward_adjustment", cfg.learner.reward_adjustment, ADJUSTMENTS)
    tactics = cfg.tactics if isinstance(cfg.tactics, dict) else dataclasses.asdict(cfg.tactics)
    try:
        Tactics.from_dict(tactics)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    e = cfg.experiment
    _integer("experiment.replications", e.replications, 1)
    _integer("experiment.rounds", e.rounds, 1)
    _integer("experiment.epoch_rounds", e.epoch_rounds, 1)
    if e.epoch_rounds > e.rounds:
        raise ConfigError(f"experiment.epoch_rounds must be <= experiment.rounds ({e.rounds}), got {e.epoch_rounds}")
    if e.cases:
        for role in ROLES:
            if getattr(cfg, role).name != "none":
                raise ConfigError(
                    f"{role}={getattr(cfg, role).name} has no effect with experiment={e.name}: its cases set the "
                    "personalities (edit experiment.cases, or use a single case)"
                )
    names = set()
    for i, case in enumerate(cfg.cases()):
        _choice(f"experiment.cases[{i}].opponent", case.opponent, OPPONENTS)
        for role in ROLES:
            _choice(f"experiment.cases[{i}].{role}", getattr(case, role), PERSONALITIES)
        if case.name in names:
            raise ConfigError(f"experiment.cases[{i}] repeats the case {case.name!r}; each case must appear once")
        names.add(case.name)
    if cfg.threads is not None:
        _integer("threads", cfg.threads, 1)
    minutes = cfg.logger.checkpoint_minutes
    if isinstance(minutes, bool) or not isinstance(minutes, (int, float)) or minutes <= 0:
        raise ConfigError(f"logger.checkpoint_minutes must be a number > 0, got {minutes!r}")
    if not (isinstance(cfg.resume, bool) or isinstance(cfg.resume, str)):
        raise ConfigError(f"resume must be false, true or a run folder, got {cfg.resume!r}")
    return cfg
