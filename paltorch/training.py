"""The PAL training run: B battles of PAL team 0 against an opponent, learning every turn.

``run(cfg)`` runs a whole configured run: its cases as one batch, per-round metrics,
TensorBoard, checkpoints, resume and the result files. The turns are played by the training loop
of ``training.loop`` (``paltorch.loops``: the TorchRL modules one step at a time, or the fused
compiled loop many turns per call; the same numbers), between whose calls this module logs,
checkpoints and answers signals. ``build`` / ``learn`` (``paltorch.learning``) are re-exported
here. The Hydra app (``scripts/train.py``) calls ``run``; this module never imports hydra.
"""

from __future__ import annotations

import dataclasses
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import torch
from tensordict import TensorDict
from torch import Tensor

from paltorch.arena.config import default_backend
from paltorch.cases import CaseBatch, case_info
from paltorch.compiled.threads import get_threads, set_threads
from paltorch.config import NEURAL_KEYS, CaseSettings, ConfigError, TrainConfig, validate
from paltorch.learning import LearnResult, build, learn  # noqa: F401  (re-exported: training.build / learn)
from paltorch.loops import check_loop, make_loop
from paltorch.metrics.energy_derivative import epochs, mean_and_standard_error
from paltorch.metrics.rounds import RoundRecorder
from paltorch.metrics.tensorboard import CaseWriter
from paltorch.outputs import (
    CHECKPOINT_FILE,
    RUN_FILE,
    CheckpointError,
    load_checkpoint,
    read_status,
    save_checkpoint,
    write_case,
    write_json,
)
from paltorch.pal.models import resolve_spec, robot_labels
from paltorch.pal.personality import ROLES
from paltorch.pal.qtable import TabularQLearner
from paltorch.replay import CLIP_FPS, battle_clips
from paltorch.robots.tactics import Tactics
from paltorch.state import StateMismatch, load_state, state_of


# ---------------------------------------------------------------------------------------- run(cfg)
@dataclass
class CaseSummary:
    """Where a case's results are and its last-epoch team ED (mean and s.e. over replications),
    with the last epoch of every replication (battle): team ED of both teams and the PAL team's win
    rate (the fraction of the epoch's rounds it won), ``[reps]`` each."""

    name: str
    folder: Path
    last_epoch_ed: float
    last_epoch_ed_se: float
    battle_ed: tuple[float, ...] = ()
    battle_opponent_ed: tuple[float, ...] = ()
    battle_win_rate: tuple[float, ...] = ()


@dataclass
class RunResult:
    """What ``run`` did: the cases, the battle-turns simulated and the wall time of this call."""

    run_dir: Path
    cases: list[CaseSummary]
    turns: int
    seconds: float
    resumed: bool

    @property
    def turns_per_second(self) -> float:
        return self.turns / self.seconds if self.seconds > 0 else float("nan")


COMPILE_NOTICE = (
    "compiling the compiled engine's kernels: the first run on a machine takes about a minute for it "
    "(2 cores); later runs load them from numba's cache in seconds"
)


class _CompileNotice:
    """Says once, on stderr, that the kernels are being compiled, when numba's cache has no fresh
    entry for the kernels the run calls first (``paltorch.compiled.warmup.cold_kernels``).

    ``warm``: the run draws the end-of-run battle clip, which steps a ``BattleEnv``: if that kernel is
    not cached either, a subprocess (``python -m paltorch.compiled.warmup --part env``) compiles it
    into the cache on the second core while this process compiles the loop's kernel on the first;
    ``wait`` waits for it before the clip (a failed warm-up only means the clip compiles it then)."""

    def __init__(self, loop: str | None, warm: bool = False) -> None:
        self._warmer: subprocess.Popen | None = None
        if loop is None:  # not the compiled engine
            return
        from paltorch.compiled.warmup import cold_kernels

        cold = cold_kernels(loop)
        if cold & {"reset", "loop"}:
            print(COMPILE_NOTICE, file=sys.stderr, flush=True)
            if warm and loop == "fused" and "env" in cold:
                cmd = [sys.executable, "-m", "paltorch.compiled.warmup", "--part", "env"]
                self._warmer = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def wait(self, timeout: float = 900.0) -> None:
        """Waits for the warm-up subprocess, if one runs."""
        if self._warmer is not None:
            try:
                self._warmer.wait(timeout)
            except subprocess.TimeoutExpired:
                self._warmer.kill()
            self._warmer = None

    def stop(self) -> None:
        """Ends the warm-up subprocess, if one still runs (an interrupted or failed run)."""
        if self._warmer is not None and self._warmer.poll() is None:
            self._warmer.kill()
        self.wait()


class RunInterrupted(RuntimeError):
    """SIGINT / SIGTERM stopped the run after writing a valid checkpoint."""


class _StopSignals:
    """Turns SIGINT / SIGTERM into a flag the loop checks each turn (main thread only)."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame) -> None:
        self.signal = signum

    def __exit__(self, *exc) -> None:
        for sig, handler in self._old.items():
            signal.signal(sig, handler)


def _comparable(cfg: TrainConfig) -> dict:
    """The part of a config that fixes the numbers (not where or how verbosely it runs)."""
    d = dataclasses.asdict(cfg)
    for key in ("resume", "out_dir", "threads", "logger", "run_name", "output_root", "multirun_root"):
        d.pop(key)
    return d


def _composition(d: dict) -> dict:
    """A comparable config (``_comparable``'s, or a stored one with the defaults filled in) with its
    agent models resolved: every case's per-robot vectors and the tallies, whichever way the config
    spelled them (a name, ``A`` or ``robots``; the form of older runs included)."""
    cfg = TrainConfig.from_dict(d)
    r = cfg.arena.robots_per_team
    catalog = cfg.catalog()
    out = {k: v for k, v in d.items() if k not in (*ROLES, "opponent", "personalities", "tallies")}
    out["experiment"] = {k: v for k, v in d["experiment"].items() if k != "cases"}
    for i, case in enumerate(cfg.cases()):
        out[f"case{i}"] = {"opponent": case.opponent, **{
            f"{'' if t == 0 else 'opponent_'}{role}": resolve_spec(role, spec, r, catalog)
            for t in (0, 1) for role, spec in case.specs(t).items()
        }}  # fmt: skip
    out["tallies"] = cfg.tally_rows()
    return out


def _with_defaults(stored: dict, defaults: dict) -> dict:
    """A run's stored config with the keys added since it was written, at their defaults (which
    reproduce the numbers of the code that wrote it)."""
    out = dict(stored)
    for key, value in defaults.items():
        if key not in out:
            out[key] = value
        elif isinstance(value, dict) and isinstance(out[key], dict):
            out[key] = _with_defaults(out[key], value)
    return out


def _first_difference(a, b, prefix: str = "") -> str:
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if a.get(key) != b.get(key):
                return _first_difference(a.get(key), b.get(key), f"{prefix}{key}.")
    return f"{prefix.rstrip('.')}: {b!r} in the run, {a!r} now"


def _run_dir(cfg: TrainConfig) -> tuple[Path, bool]:
    """The folder to write to and whether to resume from its checkpoint; refuses to overwrite results."""
    if isinstance(cfg.resume, str) and cfg.resume.lower() not in ("true", "false"):
        run_dir = Path(cfg.resume)
        status = read_status(run_dir)
        if status is None or not (run_dir / CHECKPOINT_FILE).is_file():
            raise ConfigError(
                f"resume: {str(run_dir)!r} is not a paltorch run folder (no {RUN_FILE} with a {CHECKPOINT_FILE})"
            )
        return run_dir, True
    resume = cfg.resume is True or (isinstance(cfg.resume, str) and cfg.resume.lower() == "true")
    run_dir = Path(cfg.out_dir)
    status = read_status(run_dir)
    if resume and status is not None and (run_dir / CHECKPOINT_FILE).is_file():
        return run_dir, True
    if resume and status is None:  # nothing there yet (e.g. a sweep job that never started): start it
        print(f"resume=true: nothing to continue in {str(run_dir)!r}; starting a new run there", file=sys.stderr)
        return run_dir, False
    if status is not None and status.get("status") == "finished":
        raise ConfigError(
            f"out_dir {str(run_dir)!r} already holds a finished run; choose another folder (hydra.run.dir=...) "
            "or seed, or remove it"
        )
    if status is not None:
        raise ConfigError(
            f"out_dir {str(run_dir)!r} already holds a {status.get('status', 'previous')} run; "
            "resume=true continues it, or choose another folder (hydra.run.dir=...)"
        )
    return run_dir, False


def _build_run(cfg: TrainConfig, batch: CaseBatch):
    """The env, policy, learner and round recorder of a run, before its first reset."""
    a, lrn = cfg.arena, cfg.learner
    neural = {k: getattr(lrn, k) for k in NEURAL_KEYS}
    env, policy, learner = build(
        batch.num_battles, batch.opponents(), batch.personalities(0), learner=lrn.name, neural=neural,
        observation=cfg.env.observation, alpha=lrn.alpha, gamma=lrn.gamma, epsilon=lrn.epsilon, seed=cfg.seed,
        reward_adjustment=cfg.learner.reward_adjustment, opponent_personality=batch.personalities(1),
        tallies=cfg.tally_rows(), personalities=cfg.catalog(),
        tactics=Tactics(**dataclasses.asdict(cfg.tactics)), battle_ids=batch.battle_ids(),
        robots_per_team=a.robots_per_team, width=a.width, height=a.height, gun_cooling_rate=a.gun_cooling_rate,
        inactivity_time=a.inactivity_time, round_tail_turns=a.round_tail_turns, max_round_turns=a.max_round_turns,
        dtype=a.dtype, device=a.device, robocode_names=a.robocode_names, backend=a.backend,
    )  # fmt: skip
    return env, policy, learner, _recorder(cfg, batch)


def _recorder(cfg: TrainConfig, batch: CaseBatch) -> RoundRecorder:
    """The run's round recorder (as ``_build_run`` makes it)."""
    dtype = torch.float64 if cfg.arena.dtype == "float64" else torch.float32
    a = cfg.arena
    return RoundRecorder(batch.num_battles, cfg.experiment.rounds, 2, a.robots_per_team, dtype, torch.device(a.device))


def _restore(run_dir: Path, objects: dict, state: dict, strict: bool = True) -> None:
    """``load_state`` of a checkpoint into ``objects``; a checkpoint that does not fit is a ``ConfigError``."""
    try:
        load_state(objects, state["tensors"], state["values"], strict=strict)
    except (StateMismatch, KeyError, TypeError) as exc:
        raise ConfigError(f"resume: {run_dir / CHECKPOINT_FILE} does not fit this run ({exc})") from None


def _run_objects(env, policy, learner, rec) -> dict:
    """The objects whose state a checkpoint holds (``paltorch.state``), by name."""
    return {"env": env, "policy": policy, "learner": learner, "recorder": rec}


def _td_of(saved: dict, env) -> TensorDict:
    """The TorchRL loop's current TensorDict from its checkpoint form."""
    return TensorDict(saved["data"], batch_size=saved["batch_size"], device=env.device)


def _case_dir(run_dir: Path, batch: CaseBatch, case: CaseSettings) -> Path:
    return run_dir if len(batch.cases) == 1 else run_dir / case.name


def _progress(cfg: TrainConfig, initial: int):
    from tqdm.auto import tqdm

    return tqdm(
        total=cfg.experiment.rounds, initial=initial, unit="round", desc="rounds (slowest battle)",
        disable=not cfg.logger.progress, dynamic_ncols=True, leave=True,
    )  # fmt: skip


def run(cfg: TrainConfig, warm_clip: bool = False) -> RunResult:
    """Runs (or resumes) every case of ``cfg`` as one batch and writes the per-case outputs.

    ``warm_clip``: when the kernels are not in numba's cache, compile the end-of-run battle clip's
    env step in a subprocess beside the loop's kernel (``scripts/train.py`` does: a first run on a
    2-core machine then uses both cores for the compile).

    Raises ``ConfigError`` for bad input (before anything is written) and ``RunInterrupted`` after
    SIGINT / SIGTERM (with a valid checkpoint written).
    """
    validate(cfg)
    run_dir, resuming = _run_dir(cfg)
    if cfg.threads is not None:
        torch.set_num_threads(cfg.threads)
    set_threads(torch.get_num_threads())  # the compiled engine follows torch (a joblib worker's 1 included)
    e = cfg.experiment
    backend = cfg.arena.backend or default_backend(cfg.arena.device)
    loop_name = check_loop(cfg.training.loop, backend, cfg.learner.name)
    batch = CaseBatch(cfg.cases(), e.replications)
    compiled_loop = loop_name if backend == "numba" else None  # the compiled engine's kernels are used
    clip = warm_clip and bool(cfg.logger.tensorboard and cfg.logger.battle_clip)  # the clip steps a BattleEnv
    if resuming:
        try:
            state = load_checkpoint(run_dir)
        except CheckpointError as exc:
            raise ConfigError(f"resume: {exc}") from None
        stored = _composition(_with_defaults(state["config"], _comparable(TrainConfig())))
        now = _composition(_comparable(cfg))
        if now != stored:
            diff = _first_difference(now, stored)
            raise ConfigError(f"resume: the run in {str(run_dir)!r} has a different config ({diff})")
        logged, turns_before = state["logged_rounds"], state["turns"]
        if read_status(run_dir).get("status") == "finished":  # nothing to play: the recorder is enough
            rec = _recorder(cfg, batch)
            _restore(run_dir, {"recorder": rec}, state, strict=False)
            return _summaries(run_dir, batch, rec, cfg, 0, 0.0, True)
        notice = _CompileNotice(compiled_loop, clip)
        env, policy, learner, rec = _build_run(cfg, batch)
        td = env.reset()
        try:
            _restore(run_dir, _run_objects(env, policy, learner, rec), state)
        except ConfigError:
            notice.stop()
            raise
        td = _td_of(state["td"], env) if state["td"] is not None else td
        if state.get("learner_extra") is not None:  # what a learner keeps beside its tensors (a PPO rollout)
            learner.load_extra_state(state["learner_extra"])
    else:
        run_dir.mkdir(parents=True, exist_ok=True)
        notice = _CompileNotice(compiled_loop, clip)
        env, policy, learner, rec = _build_run(cfg, batch)
        td = env.reset()
        logged, turns_before = [0] * len(batch.cases), 0
    writers = []
    if cfg.logger.tensorboard:
        writers = [
            CaseWriter(_case_dir(run_dir, batch, c), e.epoch_rounds, logged[i], resuming)
            for i, c in enumerate(batch.cases)
        ]

    def checkpoint(status: str) -> None:
        for w in writers:
            w.flush()
        now = [w.logged_rounds for w in writers] if writers else logged
        tensors, values = state_of(_run_objects(env, policy, learner, rec))
        loop_td = loop.checkpoint_td()
        save_checkpoint(run_dir, {
            "config": _comparable(cfg), "tensors": tensors, "values": values,
            "td": None if loop_td is None else {"batch_size": list(loop_td.batch_size), "data": loop_td.to_dict()},
            "learner_extra": learner.extra_state() if hasattr(learner, "extra_state") else None,
            "logged_rounds": now, "turns": turns_before + turns,
        })  # fmt: skip
        write_json(run_dir / RUN_FILE, {
            "status": status, "cases": [c.name for c in batch.cases], "replications": e.replications,
            "rounds": e.rounds, "rounds_done_min": int(rec.done_rounds.min()), "battle_turns": turns_before + turns,
            "torch_threads": torch.get_num_threads(), "numba_threads": get_threads(),
            "backend": env.base_env.backend, "loop": loop.name, "device": str(env.device),
            "battle_turns_this_call": turns, "loop_seconds_this_call": round(time.monotonic() - start, 3),
        })  # fmt: skip

    turns = 0
    start = last_save = time.monotonic()
    loop = make_loop(loop_name, env, policy, learner, rec, td)
    try:
        checkpoint("running")
        bar = _progress(cfg, int(rec.done_rounds.min()))
        remaining = bool(rec.active.any())
        with _StopSignals() as stop, torch.no_grad():
            while remaining:
                played, ended = loop.play()
                turns += played
                if ended:
                    remaining = bool(rec.active.any())
                    for i, w in enumerate(writers):
                        sl = batch.battles(i)
                        done_rounds = int(rec.done_rounds[sl].min())
                        if hasattr(learner, "rewards") and done_rounds > w.logged_rounds:
                            w.log_scalars(learner.rewards.take(sl), done_rounds)
                        w.log_rounds(rec.team_ed[sl], rec.decided_turn[sl], rec.winner[sl],
                                     {r: v[sl] for r, v in rec.actions.items()}, done_rounds)  # fmt: skip
                    slowest = int(rec.done_rounds.min())
                    if slowest > bar.n:
                        bar.update(slowest - bar.n)
                    bar.set_postfix_str(f"{turns / (time.monotonic() - start):,.0f} battle-turns/s", refresh=False)
                if stop.signal is not None:
                    checkpoint("interrupted")
                    raise RunInterrupted(
                        f"stopped by signal {stop.signal}; checkpoint in {str(run_dir)!r} "
                        f"({int(rec.done_rounds.min())}/{e.rounds} rounds); resume=true continues it"
                    )
                if time.monotonic() - last_save >= 60.0 * cfg.logger.checkpoint_minutes:
                    checkpoint("running")
                    last_save = time.monotonic()
        bar.close()
        seconds = time.monotonic() - start
        checkpoint("running")
        notice.wait()
        result = _finish(run_dir, batch, rec, learner, writers, cfg, turns, seconds, resuming)
        checkpoint("finished")
        return result
    except RunInterrupted:
        raise
    except BaseException:
        if (run_dir / RUN_FILE).is_file():
            status = read_status(run_dir) or {}
            write_json(run_dir / RUN_FILE, {**status, "status": "failed"})
        raise
    finally:
        notice.stop()
        for w in writers:
            w.close()


def _finish(run_dir, batch, rec, learner, writers, cfg, turns, seconds, resumed) -> RunResult:
    """Writes every case's result files and its last TensorBoard entries."""
    e = cfg.experiment
    clips = None
    tabular = isinstance(learner, TabularQLearner)  # a neural learner has networks, not tables (no heatmaps)
    learner_keys = cfg.learner.own_keys()
    if writers and cfg.logger.battle_clip:  # one short greedy round per case, replication 0, as one batch
        first = [batch.battles(i).start for i in range(len(batch.cases))]
        if tabular:
            tables = {role: learner.tables.tables[role][first].detach() for role in ROLES}
        else:  # replication 0's networks of every case, battle-major as the clip's env wants them
            parts = [learner.case_networks(slice(b, b + 1)) for b in first]
            tables = {key: torch.cat([p[key] for p in parts]) for key in parts[0]}
        arena, tactics = dataclasses.asdict(cfg.arena), dataclasses.asdict(cfg.tactics)
        clips = battle_clips(batch.cases, tables, batch.battle_ids()[first], arena, tactics, cfg.seed,
                             learner=None if tabular else learner_keys, observation=cfg.env.observation)  # fmt: skip
    for i, case in enumerate(batch.cases):
        sl = batch.battles(i)
        qtables = {role: learner.tables.tables[role][sl].detach() for role in ROLES} if tabular else None
        if writers:
            w = writers[i]
            if cfg.logger.qtable_images and tabular:
                w.log_qtables(qtables, e.rounds)
            if clips is not None:
                w.log_clip(clips[i], e.rounds, fps=CLIP_FPS)
            m, se = _last_epoch(rec.team_ed[sl, :, 0], e.epoch_rounds)
            m1, _ = _last_epoch(rec.team_ed[sl, :, 1], e.epoch_rounds)
            k = e.rounds // e.epoch_rounds * e.epoch_rounds
            win = float((rec.winner[sl, k - e.epoch_rounds : k] == 1).double().mean())
            learner_columns = {("learner" if key == "name" else key): str(v) if isinstance(v, list) else v
                               for key, v in learner_keys.items() if key != "name" or not tabular}  # fmt: skip
            hparams = {**{r: case.label(r) for r in ROLES}, "opponent": case.opponent,
                       **{f"opponent.{r}": case.label(f"opponent_{r}") for r in ROLES}, "tallies": cfg.tallies.name,
                       **_robot_hparams(case, cfg), **learner_columns,
                       "replications": e.replications, "rounds": e.rounds, "seed": cfg.seed}  # fmt: skip
            w.log_hparams(
                hparams,
                {"hparam/last_epoch_ed": m, "hparam/last_epoch_opponent_ed": m1, "hparam/last_epoch_win_rate": win},
            )
            w.flush()
        info = {
            **case_info(case, cfg.arena.robots_per_team, cfg.catalog(), cfg.tally_rows()),
            "tallies_name": cfg.tallies.name, "replications": e.replications, "rounds": e.rounds, "epoch_rounds": e.epoch_rounds,
            "seed": cfg.seed, "learner": learner_keys, "env": dataclasses.asdict(cfg.env),
            "arena": dataclasses.asdict(cfg.arena), "tactics": dataclasses.asdict(cfg.tactics),
            "battle_turns_of_run": turns, "seconds_of_run": seconds,
        }  # fmt: skip
        networks = None if tabular else learner.case_networks(sl)
        write_case(_case_dir(run_dir, batch, case), info, rec.rows(sl), qtables, networks)
    if e.teams:
        _write_crossplay(run_dir, batch, rec, cfg)
    return _summaries(run_dir, batch, rec, cfg, turns, seconds, resumed)


def _write_crossplay(run_dir: Path, batch: CaseBatch, rec: RoundRecorder, cfg: TrainConfig) -> None:
    """The crossplay's matrix, heatmap and ranking (``paltorch.report.crossplay``) in ``run_dir``."""
    from paltorch.report.crossplay import PairBattles, write_crossplay

    e = cfg.experiment
    k = len(e.teams)
    order = [(i, j) for i in range(k) for j in range(k) if i != j]  # as ExperimentSettings.crossplay_cases
    pairs = []
    for n, (i, j) in enumerate(order):
        last = {key: v.cpu().numpy() for key, v in last_epoch_battles(rec, batch.battles(n), e.epoch_rounds).items()}
        pairs.append(PairBattles(i, j, last["ed"], last["opponent_ed"], last["win_rate"], last["opponent_win_rate"],
                                 e.epoch_rounds))  # fmt: skip
    write_crossplay(run_dir, [t.label() for t in e.teams], pairs)


def _robot_hparams(case: CaseSettings, cfg: TrainConfig) -> dict[str, str]:
    """hparams columns of a mixed team: ``commander[k]`` etc. per robot, where robots of a role differ."""
    out = {}
    for team, prefix in ((0, ""), (1, "opponent.")):
        for role, spec in case.specs(team).items():
            labels = robot_labels(spec, cfg.arena.robots_per_team)
            if len(set(labels)) > 1:
                out.update({f"{prefix}{role}[{k}]": label for k, label in enumerate(labels)})
    return out


def _last_epoch(curve: Tensor, epoch_rounds: int) -> tuple[float, float]:
    """Mean and s.e. over replications of the last whole epoch of ``curve [reps, rounds]``."""
    m, se = mean_and_standard_error(epochs(curve, epoch_rounds)[:, -1])
    return float(m), float(se)


def last_epoch_battles(rec: RoundRecorder, battles: slice, epoch_rounds: int) -> dict[str, Tensor]:
    """The last whole epoch of each battle of ``battles``: ``ed`` and ``opponent_ed`` (team ED of
    team 0 and 1, point/turn) and ``win_rate`` (fraction of its rounds team 0 won), ``[reps]`` each."""
    k = rec.rounds // epoch_rounds * epoch_rounds
    last = slice(k - epoch_rounds, k)
    return {
        "ed": epochs(rec.team_ed[battles, :, 0], epoch_rounds)[:, -1].double(),  # [reps], as _last_epoch's
        "opponent_ed": epochs(rec.team_ed[battles, :, 1], epoch_rounds)[:, -1].double(),  # [reps]
        "win_rate": (rec.winner[battles, last] == 1).double().mean(dim=1),  # [reps]
        "opponent_win_rate": (rec.winner[battles, last] == 2).double().mean(dim=1),  # [reps]
    }


def _summaries(run_dir, batch, rec, cfg, turns, seconds, resumed) -> RunResult:
    cases = []
    for i, case in enumerate(batch.cases):
        m, se = _last_epoch(rec.team_ed[batch.battles(i), :, 0], cfg.experiment.epoch_rounds)
        per = {k: tuple(v.tolist()) for k, v in last_epoch_battles(rec, batch.battles(i), cfg.experiment.epoch_rounds).items()}
        cases.append(CaseSummary(case.name, _case_dir(run_dir, batch, case), m, se, per["ed"], per["opponent_ed"],
                                 per["win_rate"]))  # fmt: skip
    return RunResult(run_dir, cases, turns, seconds, resumed)
