"""The typed configuration of a training run, as plain dataclasses (DESIGN §5).

These are the schemas of the Hydra groups in ``conf/`` (``paltorch.config_store`` registers them),
but nothing here imports hydra: ``paltorch.training.run`` takes a ``TrainConfig`` built by Hydra,
by hand, or by ``TrainConfig.from_dict``. ``validate`` checks every value and raises
``ConfigError`` with a one-line message that names the key and what is allowed.
"""

from __future__ import annotations

import dataclasses
import re
import typing
import zlib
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
from paltorch.pal.models import (
    ModelError,
    check_catalog,
    check_tallies,
    check_vector,
    paper_catalog,
    plain,
    resolve_spec,
    role_spec,
    spec_label,
)
from paltorch.pal.personality import ADJUSTMENTS, ROLES, TALLIES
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
class RoleSettings:
    """One role's personality in the PAL team (``conf/commander|driver|gunner``, each wrapping a
    ``conf/personality`` file): ``robots`` when given, else the vector ``A``, else the named one."""

    name: str = "none"  # a personality of the catalog (``personalities``): none, TS, TN, FS, FN or the user's
    A: list[Any] | None = None  # preference vector (A_S, A_N, A_T, A_F), entries >= 0; the file of ``name`` sets it
    robots: list[Any] | None = None  # one personality (name or vector) per robot, robot 0 the leader; null: all ``A``


@dataclass
class OpponentSettings:
    """The team the PAL team fights (``conf/opponent``), and the personalities of a learning one."""

    name: str = "static"  # static (MyFirstTeam) or learning (PAL learner)
    commander: Any = "none"  # learning only: a personality, a vector or one per robot (as ``commander.robots``)
    driver: Any = "none"
    gunner: Any = "none"


def _paper_tallies() -> dict[str, list[list[float]]]:
    return {role: [[float(x) for x in row] for row in rows] for role, rows in TALLIES.items()}


@dataclass
class TalliesSettings:
    """The information model (``conf/tallies``): the S/N/T/F activations of each role's actions,
    one row ``[S, N, T, F]`` per action (Tables 3-5 for ``paper``)."""

    name: str = "paper"  # a label for the run's records
    commander: list[Any] = field(default_factory=lambda: _paper_tallies()["commander"])  # 4 actions
    driver: list[Any] = field(default_factory=lambda: _paper_tallies()["driver"])  # 5 actions
    gunner: list[Any] = field(default_factory=lambda: _paper_tallies()["gunner"])  # 4 actions

    def rows(self) -> dict[str, list[list[float]]]:
        return {role: getattr(self, role) for role in ROLES}


LEARNERS = ("tabular", "dqn", "ppo")  # learner.name: Eq. 1 tables (the paper's), deep Q-networks, independent PPO
NEURAL_LEARNERS = ("dqn", "ppo")
LEARNER_KEYS = {  # the keys each learner takes besides name, gamma and reward_adjustment
    "tabular": ("alpha", "epsilon"),
    "dqn": ("epsilon", "epsilon_start", "epsilon_turns", "lr", "hidden", "share", "batch_size", "buffer_size",
            "update_every", "updates", "warmup", "tau", "discount", "double_dqn", "device"),
    "ppo": ("lr", "hidden", "share", "rollout_turns", "epochs", "clip_epsilon", "gae_lambda", "entropy_coef",
            "critic_coef", "discount", "device"),
}  # fmt: skip
NEURAL_KEYS = tuple(dict.fromkeys(k for n in NEURAL_LEARNERS for k in LEARNER_KEYS[n] if k != "epsilon"))
UNSET_MEANS = {"device": "cpu"}  # a learner's key that may be left unset (null), and what null then means
OBSERVATIONS = ("table2", "features")  # env.observation (paltorch.envs.battle_env.OBSERVATIONS)


@dataclass
class LearnerSettings:
    """The PAL agents' learner (``conf/learner``): ``tabular`` (Eq. 1, the paper's; ``learner=default``),
    ``dqn`` (``paltorch.pal.dqn``) or ``ppo`` (``paltorch.pal.ppo``). A key a learner does not take
    (``LEARNER_KEYS``) is None."""

    name: str = "tabular"  # tabular, dqn or ppo
    alpha: float | None = 0.1  # [A] tabular: learning rate, in [0, 1] (None for the neural learners: lr)
    gamma: float = 0.9  # [A] discount, in [0, 1]
    epsilon: float | None = 0.1  # [A] exploration rate, in [0, 1] (dqn: the schedule's final value; ppo: None)
    reward_adjustment: str = "scale"  # Eq. 3 on negative base rewards: scale (as printed), gains, bonus
    epsilon_start: float | None = None  # neural: exploration rate at a battle's first turn, in [0, 1]
    epsilon_turns: int | None = None  # neural: turns over which epsilon falls linearly to ``epsilon``
    lr: float | None = None  # neural: Adam's learning rate, > 0
    hidden: list[int] | None = None  # neural: hidden layer widths of the Q-networks
    share: str | None = None  # neural: one network per team of a battle (team) or per robot (robot)
    batch_size: int | None = None  # neural: transitions per network and gradient step, >= 1
    buffer_size: int | None = None  # neural: transitions each network's replay ring holds, >= 1
    update_every: int | None = None  # neural: turns between updates, >= 1
    updates: int | None = None  # neural: gradient steps per update, >= 1
    warmup: int | None = None  # neural: turns played before the first update, >= 1
    tau: float | None = None  # neural: the target network's soft-update rate, in (0, 1]
    discount: str | None = None  # neural: gamma per completed action (action, Eq. 1's) or per turn (turn)
    double_dqn: bool | None = None  # dqn: double-DQN targets
    rollout_turns: int | None = None  # ppo: turns per rollout (decisions completed meanwhile are its samples)
    epochs: int | None = None  # ppo: full-batch gradient steps per rollout
    clip_epsilon: float | None = None  # ppo: the probability ratio's clip, in (0, 1)
    gae_lambda: float | None = None  # ppo: GAE's lambda, in [0, 1]
    entropy_coef: float | None = None  # ppo: weight of the entropy bonus, >= 0
    critic_coef: float | None = None  # ppo: weight of the critic's loss, >= 0
    device: str | None = None  # neural: where the networks, replay and gradient steps run: cpu or cuda[:N] (null: cpu)

    def own_keys(self) -> dict[str, Any]:
        """The keys this learner takes, with their values (hparams, case.json)."""
        own = {"name", "gamma", "reward_adjustment", *LEARNER_KEYS.get(self.name, ())}
        return {k: v for k, v in dataclasses.asdict(self).items() if k in own}


@dataclass
class EnvSettings:
    """What the agents observe (``env``)."""

    observation: str = "table2"  # table2 (the Table 2 index) or features (paltorch.robots.features, neural learners)


def _tactics_settings() -> type:
    """``TacticsSettings``: the fields of ``Tactics`` as a mutable dataclass (one source of truth)."""
    hints = typing.get_type_hints(Tactics)
    specs = [(f.name, hints[f.name], field(default=f.default)) for f in dataclasses.fields(Tactics)]
    cls = dataclasses.make_dataclass("TacticsSettings", specs)
    cls.__doc__ = "The [A] parameters of the robot programs (``conf/tactics``); see ``Tactics``."
    cls.__module__ = __name__
    return cls


TacticsSettings = _tactics_settings()


OPPONENT_ROLES = tuple(f"opponent_{role}" for role in ROLES)  # CaseSettings fields of the opponent's roles
MAX_NAME_LENGTH = 120  # a longer case name is shortened to a hash (the full composition is in case.json)


@dataclass
class CaseSettings:
    """One case of a study: the opponent and the personality specs of each role of both teams.

    A spec is a personality name, a vector ``[A_S, A_N, A_T, A_F]`` or a list of one of these per
    robot (``paltorch.pal.models``). ``opponent_*`` are the learning opponent's (``none``: the paper's).
    """

    opponent: str = "static"  # static or learning
    commander: Any = "none"  # personality of the commanders
    driver: Any = "none"  # personality of the drivers
    gunner: Any = "none"  # personality of the gunners
    opponent_commander: Any = "none"  # the learning opponent's commanders
    opponent_driver: Any = "none"
    opponent_gunner: Any = "none"

    def label(self, role: str) -> str:
        """The label of a role's spec (``role``: ``commander`` or ``opponent_commander`` etc.)."""
        return spec_label(getattr(self, role))

    @property
    def name(self) -> str:
        """Readable folder name, e.g. ``static-C_FN-D_none-G_none``; with a learning opponent that has
        personalities, its team after ``-vs-`` (``learning-C_none-D_none-G_none-vs-C_TS-D_none-G_none``);
        a name longer than ``MAX_NAME_LENGTH`` becomes ``<opponent>-<hash>``."""
        team = "-".join(f"{role[0].upper()}_{self.label(role)}" for role in ROLES)
        name = f"{self.opponent}-{team}"
        if any(self.label(role) != "none" for role in OPPONENT_ROLES):
            name += "-vs-" + "-".join(f"{role[9].upper()}_{self.label(role)}" for role in OPPONENT_ROLES)
        if len(name) > MAX_NAME_LENGTH:
            name = f"{self.opponent}-{zlib.crc32(name.encode()):08x}"
        return name

    @property
    def varied_role(self) -> str | None:
        """The one role with a personality, or None (no personality, or several, or an opponent's)."""
        if any(self.label(role) != "none" for role in OPPONENT_ROLES):
            return None
        varied = [role for role in ROLES if self.label(role) != "none"]
        return varied[0] if len(varied) == 1 else None

    @property
    def table6_case(self) -> int | None:
        """The paper's case number (Table 6), or None for a case the paper did not run."""
        role = self.varied_role
        spec = getattr(self, role or "commander")
        return PAPER_CASES.get((self.opponent, role, spec)) if isinstance(spec, str) else None

    def specs(self, team: int) -> dict[str, Any]:
        """role -> the spec of team 0 (the PAL team) or team 1 (the opponent)."""
        return {role: getattr(self, role if team == 0 else f"opponent_{role}") for role in ROLES}


# Table 6 (paper/pal2014.yaml `cases`): (opponent, varied role, personality) -> case number.
PAPER_CASES: dict[tuple[str, str | None, str], int] = {
    (opponent, role, name): 1 + 12 * i + 4 * j + k
    for i, opponent in enumerate(OPPONENTS)
    for j, role in enumerate(("commander", "gunner", "driver"))
    for k, name in enumerate(("TS", "TN", "FS", "FN"))
}


@dataclass
class TeamSettings:
    """One PAL team of a crossplay (``experiment.teams``): a name and the spec of each role (a
    personality, a vector or one per robot, as ``CaseSettings``')."""

    name: str | None = None  # the team's name in the matrix; None: its label, e.g. C_FN-D_none-G_none
    commander: Any = "none"
    driver: Any = "none"
    gunner: Any = "none"

    def label(self) -> str:
        """``name``, or the roles' labels (``C_FN-D_none-G_none``)."""
        return self.name or "-".join(f"{role[0].upper()}_{spec_label(getattr(self, role))}" for role in ROLES)


@dataclass
class ExperimentSettings:
    """What is run: replications x rounds of one or several cases (``conf/experiment``)."""

    name: str = "single"  # single: the one case composed from opponent/commander/driver/gunner
    replications: int = PAPER_REPLICATIONS  # battles per case, run as one batch
    rounds: int = PAPER_ROUNDS  # rounds per battle
    epoch_rounds: int = EPOCH_ROUNDS  # rounds per epoch of the learning curve
    cases: list[CaseSettings] = field(default_factory=list)  # several cases in one batch; empty: single
    teams: list[TeamSettings] = field(default_factory=list)  # a crossplay: every ordered pair of these teams,
    # both learning, as the cases of one batch (``crossplay_cases``); empty: no crossplay

    def crossplay_cases(self) -> list[CaseSettings]:
        """The cases of a crossplay: team ``i`` (the PAL side, team 0) against team ``j`` (the
        learning opponent, team 1) for every ``i != j``, row-major: each pair plays on both sides."""
        return [
            CaseSettings("learning", a.commander, a.driver, a.gunner, b.commander, b.driver, b.gunner)
            for i, a in enumerate(self.teams) for j, b in enumerate(self.teams) if i != j
        ]  # fmt: skip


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
    commander: RoleSettings = field(default_factory=RoleSettings)
    driver: RoleSettings = field(default_factory=RoleSettings)
    gunner: RoleSettings = field(default_factory=RoleSettings)
    opponent: OpponentSettings = field(default_factory=OpponentSettings)
    tallies: TalliesSettings = field(default_factory=TalliesSettings)
    personalities: dict[str, Any] = field(
        default_factory=lambda: {k: list(v) for k, v in paper_catalog().items()}
    )  # the named ones (conf/personality)
    learner: LearnerSettings = field(default_factory=LearnerSettings)
    env: EnvSettings = field(default_factory=EnvSettings)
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
        if self.experiment.teams:
            return self.experiment.crossplay_cases()
        return list(self.experiment.cases) if self.experiment.cases else [self.single_case()]

    def single_case(self) -> CaseSettings:
        """The case composed from ``opponent``, ``commander``, ``driver`` and ``gunner``."""
        catalog = self.catalog()
        roles = {}
        for role in ROLES:
            node = getattr(self, role)
            roles[role] = role_spec(node.name, node.A, node.robots, catalog)
        opponent = {f"opponent_{role}": plain(getattr(self.opponent, role)) for role in ROLES}
        return CaseSettings(self.opponent.name, **roles, **opponent)

    def catalog(self) -> dict[str, tuple[float, ...]]:
        """The named personalities (``personalities``), checked."""
        try:
            return check_catalog("personalities", self.personalities)
        except ModelError as exc:
            raise ConfigError(str(exc)) from None

    def tally_rows(self) -> dict[str, tuple[tuple[float, ...], ...]]:
        """The information model (``tallies``), checked."""
        try:
            return check_tallies("tallies", self.tallies.rows())
        except ModelError as exc:
            raise ConfigError(str(exc)) from None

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
        elif name == "teams" and cls is ExperimentSettings:
            value = [_build(TeamSettings, v, f"{prefix}teams[{i}].") for i, v in enumerate(value or [])]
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


def _check_learner(lrn: LearnerSettings) -> None:
    """The learner's keys: its own set and checked, the other learners' unset (one line naming the key)."""
    _choice("learner.name", lrn.name, LEARNERS)
    _unit("learner.gamma", lrn.gamma)
    own = LEARNER_KEYS[lrn.name]
    for key in sorted({k for keys in LEARNER_KEYS.values() for k in keys} - set(own)):
        if getattr(lrn, key) is None:
            continue
        takers = "/".join(n for n, keys in LEARNER_KEYS.items() if key in keys)
        if lrn.name == "tabular":
            raise ConfigError(
                f"learner.{key} is a key of the neural learners (learner={takers}); the tabular learner takes "
                "learner.alpha, gamma, epsilon and reward_adjustment"
            )
        if key == "alpha":
            raise ConfigError(f"learner.alpha is the tabular learner's step size; learner={lrn.name} takes learner.lr")
        raise ConfigError(f"learner.{key} is a key of learner={takers}; learner={lrn.name} takes {', '.join(own)}")
    for key in own:
        if getattr(lrn, key) is None and key not in UNSET_MEANS:
            raise ConfigError(f"learner.{key} must be set for learner={lrn.name} (conf/learner/{lrn.name}.yaml sets it)")
    for key in ("alpha", "epsilon", "epsilon_start", "gae_lambda"):
        if key in own:
            _unit(f"learner.{key}", getattr(lrn, key))
    for key in ("tau", "clip_epsilon"):
        if key in own:
            value = getattr(lrn, key)
            _unit(f"learner.{key}", value)
            if value == 0:
                raise ConfigError(f"learner.{key} must be a number in (0, 1], got 0")
    for key in ("epsilon_turns", "batch_size", "buffer_size", "update_every", "updates", "warmup", "rollout_turns",
                "epochs"):  # fmt: skip
        if key in own:
            _integer(f"learner.{key}", getattr(lrn, key), 0 if key == "epsilon_turns" else 1)
    for key in ("entropy_coef", "critic_coef"):
        value = getattr(lrn, key)
        if key in own and (isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0):
            raise ConfigError(f"learner.{key} must be a number >= 0, got {value!r}")
    if lrn.name == "tabular":
        return
    if isinstance(lrn.lr, bool) or not isinstance(lrn.lr, (int, float)) or not lrn.lr > 0:
        raise ConfigError(f"learner.lr must be a number > 0, got {lrn.lr!r}")
    hidden = lrn.hidden
    if not isinstance(hidden, (list, tuple)) or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in hidden):
        raise ConfigError(f"learner.hidden must list the hidden layers' widths, integers >= 1 (e.g. [64, 64]), got {hidden!r}")
    _choice("learner.share", lrn.share, ("team", "robot"))
    _choice("learner.discount", lrn.discount, ("action", "turn") if lrn.name == "dqn" else ("action",))
    if lrn.name == "dqn" and not isinstance(lrn.double_dqn, bool):
        raise ConfigError(f"learner.double_dqn must be true or false, got {lrn.double_dqn!r}")
    _check_network_device(UNSET_MEANS["device"] if lrn.device is None else lrn.device)


def _check_network_device(device) -> None:
    """``learner.device``: ``cpu``, or ``cuda`` / ``cuda:N`` of a GPU that torch sees."""
    if not isinstance(device, str) or not re.fullmatch(r"cpu|cuda(:\d+)?", device):
        raise ConfigError(f"learner.device must be one of ['cpu', 'cuda', 'cuda:N'], got {device!r}")
    if device.startswith("cuda"):
        import torch  # only for a CUDA request

        index = int(device.split(":")[1]) if ":" in device else 0
        seen = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if index >= seen:
            raise ConfigError(f"learner.device={device}: torch sees {seen} CUDA device(s) here; use learner.device=cpu")


def _model(key: str, spec, robots: int, catalog, vector: bool = False) -> None:
    """A personality spec (``vector``: a preference vector or None), or ``ConfigError`` naming ``key``."""
    if spec is None and vector:
        return
    try:
        if vector:
            check_vector(key, spec)
        else:
            resolve_spec(key, spec, robots, catalog)
    except ModelError as exc:
        raise ConfigError(str(exc)) from None


MIN_CROSSPLAY_TEAMS = 2  # a round robin needs two teams


def _check_teams(e: ExperimentSettings, robots: int, catalog) -> None:
    """A crossplay's teams: at least two, each a valid composition, no two alike, no ``cases`` beside."""
    if e.cases:
        raise ConfigError(
            f"experiment={e.name} sets both experiment.cases and experiment.teams; a crossplay takes teams only"
        )
    if isinstance(e.teams, (str, dict)) or len(e.teams) < MIN_CROSSPLAY_TEAMS:
        raise ConfigError(
            f"experiment.teams must list at least {MIN_CROSSPLAY_TEAMS} teams for a crossplay, got {len(e.teams)}"
        )
    labels, vectors = set(), {}
    for i, team in enumerate(e.teams):
        key = f"experiment.teams[{i}]"
        if team.name is not None and (not isinstance(team.name, str) or not team.name):
            raise ConfigError(f"{key}.name must be a non-empty string or null, got {team.name!r}")
        try:
            resolved = tuple(resolve_spec(f"{key}.{role}", getattr(team, role), robots, catalog) for role in ROLES)
        except ModelError as exc:
            raise ConfigError(str(exc)) from None
        if team.label() in labels:
            raise ConfigError(f"{key} repeats the team name {team.label()!r}; each team must appear once")
        if resolved in vectors:
            raise ConfigError(f"{key} has the same composition as experiment.teams[{vectors[resolved]}]")
        labels.add(team.label())
        vectors[resolved] = i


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
    _check_learner(cfg.learner)
    _choice("env.observation", cfg.env.observation, OBSERVATIONS)
    if cfg.env.observation == "features" and cfg.learner.name == "tabular":
        raise ConfigError(
            "env.observation=features is the neural learners' input; the tabular learner (learner=default) reads "
            f"the Table 2 index: use learner={NEURAL_LEARNERS[0]} or env.observation=table2"
        )
    try:
        check_loop(cfg.training.loop, a.backend or default_backend(a.device), cfg.learner.name)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    catalog = cfg.catalog()
    cfg.tally_rows()
    r = a.robots_per_team
    for role in ROLES:
        node = getattr(cfg, role)
        _choice(role, node.name, catalog)
        _model(f"{role}.A", node.A, r, catalog, vector=True)
        if node.robots is not None:
            if isinstance(node.robots, str) or not isinstance(node.robots, (list, tuple)):
                raise ConfigError(f"{role}.robots must list one personality per robot ({r}), got {node.robots!r}")
            _model(f"{role}.robots", node.robots, r, catalog)
    _choice("opponent", cfg.opponent.name, OPPONENTS)
    for role in ROLES:
        spec = getattr(cfg.opponent, role)
        _model(f"opponent.{role}", spec, r, catalog)
        if cfg.opponent.name == "static" and spec_label(spec) != "none":
            raise ConfigError(
                f"opponent.{role}={spec_label(spec)}: the static opponent (MyFirstTeam) is scripted and has no "
                "agents to give a personality; use opponent=learning"
            )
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
    if e.teams:
        _check_teams(e, r, catalog)
    if e.cases or e.teams:
        single = cfg.single_case()
        for role in (*ROLES, *OPPONENT_ROLES):
            if single.label(role) != "none":
                key = role.replace("opponent_", "opponent.")
                raise ConfigError(
                    f"{key}={single.label(role)} has no effect with experiment={e.name}: its cases set the "
                    "personalities (edit experiment.cases, or use a single case)"
                )
    names = set()
    for i, case in enumerate([] if e.teams else cfg.cases()):
        key = f"experiment.cases[{i}]" if e.cases else None
        if key is not None:
            _choice(f"{key}.opponent", case.opponent, OPPONENTS)
            for role in (*ROLES, *OPPONENT_ROLES):
                _model(f"{key}.{role}", getattr(case, role), r, catalog)
            for role in OPPONENT_ROLES:
                if case.opponent == "static" and case.label(role) != "none":
                    raise ConfigError(
                        f"{key}.{role}={case.label(role)}: the static opponent (MyFirstTeam) is scripted and has "
                        "no agents to give a personality; use opponent: learning"
                    )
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
