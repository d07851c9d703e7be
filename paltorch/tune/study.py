"""A study over agent models, tactics and learner settings: Optuna asks, paltorch's batch plays.

``run_study(cfg, base_overrides)`` runs (or resumes, or joins) the study of ``cfg.tune`` in the run
folder ``cfg.out_dir``:

1. It asks ``tune.batch`` trials at a time. The trials of one batch that share their tactics and
   learner play as the cases of ONE training run (``paltorch.training.run``): k trials x r
   replications are its B battles, in ``trials/<first trial>/``. A trial whose composition an
   earlier trial already played gets that trial's numbers: a case's battles depend on its name,
   seed and settings only (DESIGN §7), so they would be the same bit for bit.
2. The sampler is re-seeded before every ask from ``seed`` and the number of trials so far, so the
   same seed gives the same trials, and a resumed study the same as an uninterrupted one.
3. The study lives in Optuna's storage: ``study.db`` (SQLite) by default, ``study.journal`` (a journal
   file: several processes on one machine) or an RDB URL (a cluster). A process that is killed
   leaves its trials RUNNING; ``resume=true`` finishes them, continuing their batch run from its
   checkpoint. Several processes share one study: each asks its own trials, so none runs twice.
4. At the end: the result files (``paltorch.tune.results``) and the winner's-curse re-run
   (``paltorch.tune.rerun``).

Nothing here imports hydra; ``scripts/tune.py`` is the app.
"""

from __future__ import annotations

import dataclasses
import json
import os
import socket
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from paltorch.config import (
    CaseSettings,
    ConfigError,
    LoggerSettings,
    OpponentSettings,
    RoleSettings,
    TrainConfig,
    validate,
)
from paltorch.outputs import read_status, write_json
from paltorch.tune.objectives import Objective, check_objectives, score
from paltorch.tune.settings import TuneConfig
from paltorch.tune.space import Param, assemble, check_global, parse_space

STUDY_DB = "study.db"
STUDY_JOURNAL = "study.journal"
TUNE_FILE = "tune.json"
TRIALS_DIR = "trials"
SAMPLERS = ("tpe", "random", "grid", "nsgaii", "gp")
WORKER = f"{socket.gethostname()}:{os.getpid()}"  # this process, as the trials it runs record it
POLL_SECONDS = 2.0  # how often a finished process looks whether the others' trials are done
# A trial gets its "worker" right after study.ask(): a RUNNING trial without one, younger than this, is
# another process's that it has just asked (not a stale one: waited for, not resumed).
CLAIM_SECONDS = 120.0


@dataclass
class Study:
    """A study being run: the Optuna study, its parameters and objectives, the base config."""

    cfg: TuneConfig
    run_dir: Path
    study: Any  # optuna.Study
    params: list[Param]
    objectives: list[Objective]
    base_overrides: list[str]

    @property
    def names(self) -> list[str]:
        return [o.name for o in self.objectives]


def _optuna():
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


# ------------------------------------------------------------------------------------------ storage
def storage_of(setting: str | None, run_dir: Path):
    """The Optuna storage of ``tune.storage`` and whether it can already hold the study."""
    optuna = _optuna()
    if setting is None:
        path = run_dir / STUDY_DB
        url = f"sqlite:///{path.resolve()}"
        storage = optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 300}})
        return storage, path.is_file()
    if setting == "journal":
        path = run_dir / STUDY_JOURNAL
        existed = path.is_file()
        from optuna.storages.journal import JournalFileBackend, JournalStorage

        return JournalStorage(JournalFileBackend(str(path))), existed
    if isinstance(setting, str) and "://" in setting:
        return optuna.storages.RDBStorage(setting), True
    raise ConfigError(
        f"tune.storage must be null (study.db in the run folder), journal (study.journal there) or an RDB URL "
        f"such as postgresql://user@host/db, got {setting!r}"
    )


def _sampler(cfg: TuneConfig, params: list[Param], seed: int):
    """``tune.sampler`` seeded with ``seed`` (TPE with the constant liar when trials are asked in batches)."""
    optuna = _optuna()
    t = cfg.tune
    s = optuna.samplers
    if t.sampler == "tpe":
        return s.TPESampler(seed=seed, n_startup_trials=t.startup_trials, constant_liar=t.batch > 1)
    if t.sampler == "random":
        return s.RandomSampler(seed=seed)
    if t.sampler == "grid":  # trial n takes point n of the grid shuffled by the study's seed: no re-seeding
        return _grid_sampler(optuna)(grid_of(params), seed=cfg.seed)
    if t.sampler == "nsgaii":
        return s.NSGAIISampler(seed=seed, population_size=max(2, min(50, t.batch)))
    return s.GPSampler(seed=seed, n_startup_trials=t.startup_trials)


def _grid_sampler(optuna):
    """Optuna's ``GridSampler`` without its ``after_trial`` (which calls ``study.stop()``, for
    ``study.optimize`` only: here the budget is ``tune.trials``, capped to the grid)."""

    class GridSampler(optuna.samplers.GridSampler):
        def after_trial(self, study, trial, state, values) -> None:
            pass

    return GridSampler


def grid_of(params: list[Param]) -> dict[str, list]:
    """Every value of every parameter (the grid sampler's space); a range needs a ``step``."""
    grid = {}
    for p in params:
        if p.choices is not None:
            grid[p.name] = list(p.choices)
        elif p.step is None:
            raise ConfigError(f"tune.space.{p.key}: tune.sampler=grid needs a list or a range with a step")
        else:
            n = int(round((p.high - p.low) / p.step))
            values = [p.low + i * p.step for i in range(n + 1)]  # rounded: 0.1 + 2 * 0.1 is 0.30000000000000004
            grid[p.name] = [int(round(v)) if p.integer else round(v, 12) for v in values]
    return grid


def grid_size(params: list[Param]) -> int:
    n = 1
    for values in grid_of(params).values():
        n *= len(values)
    return n


def _derived_seed(seed: int, n: int) -> int:
    """The sampler's seed before the ask of trial ``n`` (a hash of the study's seed and ``n``)."""
    import torch

    from paltorch.arena.rng import hash_words

    return int(hash_words(seed & 0xFFFFFFFF, torch.tensor([n], dtype=torch.int64))[0]) & 0x7FFFFFFF


# ------------------------------------------------------------------------------------------- checks
def check(cfg: TuneConfig) -> tuple[list[Param], list[Objective]]:
    """Validates the base config and ``tune``; ``ConfigError`` with one line naming the key."""
    validate(cfg)
    t = cfg.tune
    for key in ("trials", "batch"):
        value = getattr(t, key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ConfigError(f"tune.{key} must be an integer >= 1, got {value!r}")
    if t.sampler not in SAMPLERS:
        raise ConfigError(f"tune.sampler must be one of {list(SAMPLERS)}, got {t.sampler!r}")
    if isinstance(t.startup_trials, bool) or not isinstance(t.startup_trials, int) or t.startup_trials < 0:
        raise ConfigError(f"tune.startup_trials must be an integer >= 0, got {t.startup_trials!r}")
    params = parse_space(t.space, cfg)
    objectives = check_objectives(t.objectives, t.target)
    if t.sampler == "grid":
        grid_of(params)
    if t.sampler == "gp" and len(objectives) > 1:
        raise ConfigError("tune.sampler=gp takes one objective; use tpe or nsgaii for several")
    r = t.rerun
    if isinstance(r.top, bool) or not isinstance(r.top, int) or r.top < 0:
        raise ConfigError(f"tune.rerun.top must be an integer >= 0, got {r.top!r}")
    if r.rounds is not None and (isinstance(r.rounds, bool) or not isinstance(r.rounds, int)
                                 or r.rounds < cfg.experiment.epoch_rounds):  # fmt: skip
        raise ConfigError(f"tune.rerun.rounds must be an integer >= experiment.epoch_rounds "
                          f"({cfg.experiment.epoch_rounds}) or null, got {r.rounds!r}")  # fmt: skip
    if r.replications is not None and (isinstance(r.replications, bool) or not isinstance(r.replications, int)
                                       or r.replications < 2):  # fmt: skip
        raise ConfigError(
            f"tune.rerun.replications must be an integer >= 2 (a Welch test) or null, got {r.replications!r}"
        )
    if not isinstance(r.baselines, list) or not r.baselines or not all(isinstance(b, dict) for b in r.baselines):
        raise ConfigError(
            f"tune.rerun.baselines must be a non-empty list of mappings (key: value), got {r.baselines!r}"
        )
    from paltorch.tune.rerun import baseline_values

    for i, b in enumerate(r.baselines):
        baseline_values(cfg, b, f"tune.rerun.baselines[{i}]")
    return params, objectives


def _identity(cfg: TuneConfig) -> dict:
    """What fixes a study's trials: the base config's numbers and the search (not its length or where)."""
    from paltorch.training import _comparable

    base = TrainConfig(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(TrainConfig)})
    tune = dataclasses.asdict(cfg.tune)
    for key in ("trials", "storage", "worker", "rerun", "name"):
        tune.pop(key)
    return json.loads(json.dumps({"base": _comparable(base), "tune": tune}))


# -------------------------------------------------------------------------------------- the trials
def _base_config(cfg: TuneConfig) -> TrainConfig:
    """The training config of the trials' base (``cfg`` without ``tune``), a deep copy."""
    import copy

    return copy.deepcopy(TrainConfig(**{f.name: getattr(cfg, f.name) for f in dataclasses.fields(TrainConfig)}))


def trial_cases(base: TrainConfig, specs: dict[tuple[int, str], Any]) -> list[CaseSettings]:
    """The base config's cases with a trial's team specs in place."""
    fields = {f"{'opponent_' if team else ''}{role}": spec for (team, role), spec in specs.items()}
    return [dataclasses.replace(case, **fields) for case in base.cases()]


def run_config(
    base: TrainConfig, cases: list[CaseSettings], globals_: dict[str, Any], out_dir: Path, seed: int, reps: int
) -> TrainConfig:
    """The training run that plays ``cases`` with ``globals_`` (``tactics.*`` / ``learner.*``) in ``out_dir``."""
    import copy

    cfg = copy.deepcopy(base)
    groups: dict[str, dict] = {"tactics": {}, "learner": {}}
    for key, value in globals_.items():
        group, _, name = key.partition(".")
        groups[group][name] = value
    cfg.tactics = dataclasses.replace(cfg.tactics, **groups["tactics"])
    cfg.learner = dataclasses.replace(cfg.learner, **groups["learner"])
    cfg.commander, cfg.driver, cfg.gunner = RoleSettings(), RoleSettings(), RoleSettings()
    cfg.opponent = OpponentSettings(name=cfg.opponent.name)
    cfg.experiment = dataclasses.replace(cfg.experiment, name="tune", cases=list(cases), teams=[], replications=reps)
    cfg.logger = LoggerSettings(tensorboard=False, checkpoint_minutes=base.logger.checkpoint_minutes,
                                progress=base.logger.progress, qtable_images=False, battle_clip=False)  # fmt: skip
    cfg.seed, cfg.out_dir = seed, str(out_dir)
    cfg.resume = read_status(out_dir) is not None  # continue a batch run a killed process left
    return cfg


def play(base: TrainConfig, groups: list[tuple[Path, dict, list[CaseSettings]]], seed: int, reps: int,
         rounds: int | None = None):  # fmt: skip
    """Plays each ``(folder, globals, cases)`` as one training run (``rounds``: None, the base's);
    ``[globals, case name]`` (JSON) -> ``CaseSummary``."""
    from paltorch.training import run

    out = {}
    for folder, globals_, cases in groups:
        unique = list({c.name: c for c in cases}.values())
        cfg = run_config(base, unique, globals_, folder, seed, reps)
        if rounds is not None:
            cfg.experiment.rounds = rounds
        result = run(cfg)
        for c in result.cases:
            out[json.dumps([sorted(globals_.items()), c.name])] = c
    return out


def _key(globals_: dict, cases: list[CaseSettings]) -> str:
    """What fixes a trial's numbers (with the study's seed and replications): its globals and cases."""
    return json.dumps({"globals": sorted(globals_.items()), "cases": [c.name for c in cases]})


def _just_asked(trial) -> bool:
    """Whether ``trial`` was asked by a process that has not recorded itself on it yet (``CLAIM_SECONDS``)."""
    import datetime

    started = trial.datetime_start
    fresh = started is not None and (datetime.datetime.now() - started).total_seconds() < CLAIM_SECONDS
    return "worker" not in trial.user_attrs and fresh


def _alive(worker: str | None) -> bool:
    """Whether the process ``host:pid`` may still run its trials (another host: assumed so)."""
    if not worker:
        return False
    host, _, pid = worker.rpartition(":")
    if host != socket.gethostname():
        return True
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, ValueError):
        return True
    return True


class Runner:
    """Asks, plays and tells the trials of one process."""

    def __init__(self, s: Study) -> None:
        self.s = s
        self.base = _base_config(s.cfg)
        self.trials: dict[int, Any] = {}  # number -> optuna.Trial this process holds

    def _frozen(self):
        return self.s.study.get_trials(deepcopy=False)

    def _trial(self, frozen):
        from optuna.trial import Trial

        return self.trials.get(frozen.number) or Trial(self.s.study, frozen._trial_id)

    def counted(self) -> int:
        from optuna.trial import TrialState

        states = (TrialState.COMPLETE, TrialState.RUNNING, TrialState.WAITING)
        return sum(t.state in states for t in self._frozen())

    def ask(self, k: int) -> list[tuple[int, dict]]:
        """``k`` new trials (fewer where other processes took the rest of the budget)."""
        from optuna.trial import TrialState

        s, cfg = self.s, self.s.cfg
        asked = []
        for _ in range(k):
            n = len(self._frozen())
            s.study.sampler = _sampler(cfg, s.params, _derived_seed(cfg.seed, n))
            trial = s.study.ask()
            trial.set_user_attr("worker", WORKER)
            values = {p.name: p.suggest(trial) for p in s.params}
            self.trials[trial.number] = trial
            asked.append((trial.number, values))
        # over budget: another process asked at the same time; the trials past the budget are not run
        live = [t.number for t in self._frozen() if t.state != TrialState.FAIL]
        keep = set(sorted(live)[: cfg.tune.trials])
        for number, _ in asked:
            if number not in keep:
                self.trials[number].set_user_attr("over_budget", True)
                s.study.tell(self.trials.pop(number), state=TrialState.FAIL)
        return [(n, v) for n, v in asked if n in keep]

    def stale(self) -> list:
        """RUNNING trials whose process is gone (this machine's, or with no worker recorded and not just asked)."""
        from optuna.trial import TrialState

        return [t for t in self._frozen() if t.state == TrialState.RUNNING and not _alive(t.user_attrs.get("worker"))
                and not _just_asked(t)]  # fmt: skip

    def evaluate(self, asked: list[tuple[int, dict]]) -> None:
        """Plays and tells ``asked``: duplicates of finished trials from their numbers, the rest in
        batch runs grouped by their globals."""
        from optuna.trial import TrialState

        s = self.s
        done = {t.user_attrs.get("key"): t for t in self._frozen() if t.state == TrialState.COMPLETE}
        groups: dict[str, list] = {}
        for number, values in asked:
            specs, globals_ = assemble(s.params, values)
            trial = self._trial_by_number(number)
            try:
                for key, value in globals_.items():
                    check_global(key, value)
                cases = trial_cases(self.base, specs)
                reps = s.cfg.experiment.replications  # the values are checked; nothing is written
                validate(run_config(self.base, cases, globals_, s.run_dir / TRIALS_DIR / "check", s.cfg.seed, reps))
            except ConfigError as exc:
                trial.set_user_attr("error", str(exc))
                s.study.tell(trial, state=TrialState.FAIL)
                print(f"trial {number}: {exc}", file=sys.stderr)
                continue
            key = _key(globals_, cases)
            trial.set_user_attr("key", key)
            if key in done:
                earlier = done[key]
                for attr in ("se", "battles", "cases", "folder"):
                    trial.set_user_attr(attr, earlier.user_attrs.get(attr))
                trial.set_user_attr("same_as", earlier.number)
                self._tell(trial, earlier.values)
                continue
            groups.setdefault(json.dumps(sorted(globals_.items())), []).append((number, values, globals_, cases, key))
        for members in groups.values():
            folder = f"{TRIALS_DIR}/{members[0][0]:05d}"
            for number, *_ in members:
                self._trial_by_number(number).set_user_attr("folder", folder)
            self._play_folder(folder, members)

    def _trial_by_number(self, number: int):
        if number not in self.trials:
            frozen = next(t for t in self._frozen() if t.number == number)
            self.trials[number] = self._trial(frozen)
        return self.trials[number]

    def _play_folder(self, folder: str, members: list) -> None:
        from optuna.trial import TrialState

        s = self.s
        globals_ = members[0][2]
        cases = [c for m in members for c in m[3]]
        start = time.monotonic()
        summaries = play(self.base, [(s.run_dir / folder, globals_, cases)], s.cfg.seed,
                         s.cfg.experiment.replications)  # fmt: skip
        seconds = time.monotonic() - start
        running = {t.number for t in self._frozen() if t.state == TrialState.RUNNING}
        for number, _, g, trial_cases_, _ in members:
            if number not in running:
                continue
            mine = [summaries[json.dumps([sorted(g.items()), c.name])] for c in trial_cases_]
            scores = [score(o, mine, s.cfg.tune.target) for o in s.objectives]
            trial = self._trial_by_number(number)
            trial.set_user_attr("se", [se for _, se in scores])
            trial.set_user_attr("battles", sum(len(c.battle_ed) for c in mine))
            trial.set_user_attr("cases", [c.name for c in trial_cases_])
            trial.set_user_attr("batch_seconds", round(seconds, 3))
            self._tell(trial, [m for m, _ in scores])

    def _tell(self, trial, values) -> None:
        """Finishes ``trial`` with ``values`` and writes its TensorBoard hparams row."""
        from paltorch.tune.results import log_trial_hparams

        self.s.study.tell(trial, list(values))
        self.trials.pop(trial.number, None)
        log_trial_hparams(self.s, trial.number)

    def resume_stale(self) -> int:
        """Finishes the trials a killed process left RUNNING: the ones of a batch run continue it
        from its checkpoint (with every trial of that batch, so that its cases are the same)."""
        stale = self.stale()
        if not stale:
            return 0
        for t in stale:
            self._trial_by_number(t.number).set_user_attr("worker", WORKER)
        by_folder: dict[str | None, list] = {}
        for t in stale:
            by_folder.setdefault(t.user_attrs.get("folder"), []).append(t)
        loose = [(t.number, dict(t.params)) for t in by_folder.pop(None, [])]
        for folder in sorted(by_folder):
            members = []
            for t in sorted(self._frozen(), key=lambda t: t.number):
                if t.user_attrs.get("folder") == folder and "same_as" not in t.user_attrs:
                    specs, globals_ = assemble(self.s.params, dict(t.params))
                    cases = trial_cases(self.base, specs)
                    members.append((t.number, dict(t.params), globals_, cases, _key(globals_, cases)))
            self._play_folder(folder, members)
        if loose:
            self.evaluate(loose)
        return len(stale)

    def wait_for_others(self) -> None:
        """Waits while other live processes of this machine still run trials of the study (or have just asked one)."""
        from optuna.trial import TrialState

        while True:
            others = [t for t in self._frozen() if t.state == TrialState.RUNNING
                      and (_just_asked(t) or (t.user_attrs.get("worker") != WORKER and _alive(t.user_attrs.get("worker"))
                           and t.user_attrs.get("worker", "").rpartition(":")[0] == socket.gethostname()))]  # fmt: skip
            if not others:
                return
            time.sleep(POLL_SECONDS)


# --------------------------------------------------------------------------------------------- run
@dataclass
class TuneResult:
    run_dir: Path
    complete: int  # finished trials of the study
    played_here: int  # trials this process played or finished
    rows: list[dict]  # trials.csv
    best: list[dict]  # the best trial(s) (several objectives: the Pareto front)
    rerun: list[dict] | None  # the re-run's rows, where this process did it or found it done
    seconds: float
    storage: str  # where the study is, as optuna-dashboard opens it


def _study_dir(cfg: TuneConfig) -> tuple[Path, bool]:
    """The run folder and whether to continue a study there; refuses to start over a study."""
    resume = cfg.resume is True or (isinstance(cfg.resume, str) and cfg.resume.lower() == "true")
    if isinstance(cfg.resume, str) and cfg.resume.lower() not in ("true", "false"):
        return Path(cfg.resume), True
    return Path(cfg.out_dir), resume


def run_study(cfg: TuneConfig, base_overrides: list[str] | None = None) -> TuneResult:
    """Runs, resumes (``resume=true``) or joins the study of ``cfg.tune`` in ``cfg.out_dir``."""
    optuna = _optuna()
    params, objectives = check(cfg)
    run_dir, resume = _study_dir(cfg)
    t = cfg.tune
    if t.sampler == "grid" and t.trials > grid_size(params):
        print(f"tune.trials={t.trials} > the grid's {grid_size(params)} points: the study stops there", file=sys.stderr)
        t.trials = grid_size(params)
    run_dir.mkdir(parents=True, exist_ok=True)
    storage, existed = storage_of(t.storage, run_dir)
    names = optuna.study.get_all_study_names(storage) if existed else []
    if t.study_name in names and not resume:
        raise ConfigError(
            f"{str(run_dir)!r} already holds the study {t.study_name!r}; resume=true continues it (more trials: "
            "resume=true tune.trials=N), or choose another folder (hydra.run.dir=...) or seed"
        )
    directions = [o.direction for o in objectives]
    study = optuna.create_study(storage=storage, study_name=t.study_name, directions=directions, load_if_exists=True)
    identity = _identity(cfg)
    stored = study.user_attrs.get("identity")
    if stored is None:
        study.set_user_attr("identity", identity)
        study.set_user_attr("objectives", [o.name for o in objectives])
    elif stored != identity:
        from paltorch.training import _first_difference

        raise ConfigError(
            f"resume: the study in {str(run_dir)!r} has a different config ({_first_difference(identity, stored)})"
        )
    s = Study(cfg, run_dir, study, params, objectives, list(base_overrides or []))
    write_json(run_dir / TUNE_FILE, {"status": "running", "study_name": t.study_name, "storage": t.storage,
                                     "objectives": s.names, "trials": t.trials, "base_overrides": s.base_overrides})  # fmt: skip
    start = time.monotonic()
    runner = Runner(s)
    played = runner.resume_stale() if resume else 0
    while True:
        remaining = t.trials - runner.counted()
        if remaining <= 0:
            break
        asked = runner.ask(min(t.batch, remaining))
        if not asked:
            break
        played += len(asked)
        runner.evaluate(asked)
        done = sum(tr.state.name == "COMPLETE" for tr in runner._frozen())
        print(f"trials: {done}/{t.trials} complete ({time.monotonic() - start:.0f} s)", file=sys.stderr, flush=True)
    runner.wait_for_others()
    from paltorch.tune.rerun import rerun_best
    from paltorch.tune.results import write_results

    rows, best = write_results(s)
    rerun = rerun_best(s, best, rows)
    if rerun is not None:
        rows, best = write_results(s)  # the re-run's numbers beside the search's in best_overrides.txt
    complete = len(rows)
    write_json(run_dir / TUNE_FILE, {**json.loads((run_dir / TUNE_FILE).read_text()),
                                     "status": "finished" if complete >= t.trials else "incomplete",
                                     "complete_trials": complete})  # fmt: skip
    where = {None: f"sqlite:///{run_dir / STUDY_DB}", "journal": str(run_dir / STUDY_JOURNAL)}.get(t.storage, t.storage)
    return TuneResult(run_dir, complete, played, rows, best, rerun, time.monotonic() - start, where)
