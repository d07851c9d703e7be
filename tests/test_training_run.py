"""``paltorch.training.run``: result files, batched = separate, resume = uninterrupted, refusals."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from paltorch.config import ConfigError, TrainConfig
from paltorch.outputs import load_checkpoint, read_status
from paltorch.training import RunInterrupted, run

SMALL = {
    "experiment": {"replications": 2, "rounds": 6, "epoch_rounds": 2},
    "arena": {"max_round_turns": 40},
    "logger": {"progress": False, "qtable_images": False},
}


def config(out: Path, **extra) -> TrainConfig:
    values = {**SMALL, "out_dir": str(out)}
    for key, value in extra.items():
        values[key] = {**values.get(key, {}), **value} if isinstance(value, dict) else value
    return TrainConfig.from_dict(values)


def results(folder: Path) -> dict:
    m = np.load(folder / "metrics.npz")
    out = {k: m[k] for k in m.files}
    out.update({f"q_{k}": v.numpy() for k, v in torch.load(folder / "qtables.pt").items()})
    return out


def assert_same(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def ed_curve(folder: Path) -> list[tuple[int, float]]:
    acc = EventAccumulator(str(folder), size_guidance={"scalars": 0})
    acc.Reload()
    return [(e.step, e.value) for e in acc.Scalars("ed/team")]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """An uninterrupted run of the small learning-opponent case."""
    out = tmp_path_factory.mktemp("reference")
    result = run(config(out, opponent={"name": "learning"}, commander={"name": "FN"}))
    assert result.turns > 0 and not result.resumed
    return out


def test_result_files(reference):
    rows = results(reference)
    assert rows["team_ed"].shape == (12, 2) and rows["robot_ed"].shape == (12, 10)
    assert rows["q_commander"].shape == (2, 2, 5, 72, 4) and rows["actions_driver"].shape == (12, 2, 5)
    assert (rows["decided_turn"] >= 1).all() and (rows["decided_turn"] <= 40).all()
    assert rows["actions_gunner"][:, 1].sum() > 0  # the learning opponent chooses too
    assert read_status(reference)["status"] == "finished"
    info = (reference / "case.json").read_text()
    assert '"name": "learning-C_FN-D_none-G_none"' in info and '"table6_case": 16' in info
    steps = [s for s, _ in ed_curve(reference)]
    assert steps == [1, 2, 3, 4, 5, 6]


def test_a_finished_run_is_never_overwritten(reference):
    with pytest.raises(ConfigError, match="already holds a finished run"):
        run(config(reference, opponent={"name": "learning"}, commander={"name": "FN"}))
    again = run(config(reference, opponent={"name": "learning"}, commander={"name": "FN"}, resume=True))
    assert again.turns == 0 and again.resumed


def test_resume_checks_the_folder_and_the_config(tmp_path, reference):
    with pytest.raises(ConfigError, match="is not a paltorch run folder"):
        run(config(tmp_path / "x", resume=str(tmp_path)))
    fresh = run(config(tmp_path / "y", resume=True))  # nothing to continue (a sweep job never started): starts
    assert not fresh.resumed and read_status(tmp_path / "y")["status"] == "finished"
    with pytest.raises(ConfigError, match=r"different config \(case0.commander"):
        run(config(reference, opponent={"name": "learning"}, commander={"name": "TS"}, resume=True))
    with pytest.raises(ConfigError, match=r"different config \(training.loop: None in the run, 'torchrl' now"):
        run(config(reference, opponent={"name": "learning"}, commander={"name": "FN"}, resume=True,
                   training={"loop": "torchrl"}))  # fmt: skip


def test_a_run_written_before_a_config_key_existed_resumes_at_its_default(tmp_path, reference):
    """Keys added later (``learner.reward_adjustment``) take their defaults, which give the old numbers."""
    import shutil

    from paltorch.outputs import CHECKPOINT_FILE

    old = tmp_path / "old"
    shutil.copytree(reference, old)
    state = load_checkpoint(old)
    del state["config"]["learner"]["reward_adjustment"]
    torch.save(state, old / CHECKPOINT_FILE)
    again = run(config(old, opponent={"name": "learning"}, commander={"name": "FN"}, resume=True))
    assert again.resumed
    with pytest.raises(
        ConfigError, match=r"different config \(learner.reward_adjustment: 'scale' in the run, 'gains' now"
    ):
        run(config(old, opponent={"name": "learning"}, commander={"name": "FN"}, resume=True,
                   learner={"reward_adjustment": "gains"}))  # fmt: skip


def test_an_unknown_reward_adjustment_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"learner.reward_adjustment must be one of \['scale', 'gains', 'bonus'\]"):
        run(config(tmp_path, learner={"reward_adjustment": "half"}))
    assert not tmp_path.joinpath("run.json").exists()


def _signal_when(folder: Path, rounds: int, sig: int) -> threading.Thread:
    """Sends ``sig`` to this process once the run has finished ``rounds`` rounds (run.json)."""

    def watch():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            status = read_status(folder)
            if status and status.get("rounds_done_min", 0) >= rounds:
                os.kill(os.getpid(), sig)
                return
            time.sleep(0.02)

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    return thread


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupt_then_resume_equals_uninterrupted(tmp_path, reference, sig):
    """The TorchRL loop, stopped by a signal and resumed, gives the numbers of the uninterrupted
    reference (which ran the default fused loop)."""
    extra = {"opponent": {"name": "learning"}, "commander": {"name": "FN"}, "logger": {"checkpoint_minutes": 0.0005},
             "training": {"loop": "torchrl"}}  # fmt: skip
    watcher = _signal_when(tmp_path, 2, sig)
    with pytest.raises(RunInterrupted, match="resume=true continues it"):
        run(config(tmp_path, **extra))
    watcher.join()
    status = read_status(tmp_path)
    assert status["status"] == "interrupted" and 2 <= status["rounds_done_min"] < 6
    assert not (tmp_path / "metrics.npz").exists() and not (tmp_path / "case.json").exists()
    result = run(config(tmp_path, resume=True, **extra))
    assert result.resumed
    assert_same(results(tmp_path), results(reference))
    assert ed_curve(tmp_path) == ed_curve(reference)


def _slow_fused_calls(turns: int, pause: float, signal_after_rounds: int | None = None) -> None:
    """Makes the fused loop play at most ``turns`` turns per call and pause ``pause`` s after each
    (a slow machine), and, if given, send SIGINT to this process once every battle has played
    ``signal_after_rounds`` rounds: the fused loop runs a tiny run in milliseconds, faster than a
    watcher could interrupt it."""
    import paltorch.loops.fused_loop as fused_loop

    fused_loop._MAX_TURNS = turns
    play = fused_loop.FusedTrainingLoop.play

    def slow_play(self):
        out = play(self)
        time.sleep(pause)
        if signal_after_rounds is not None and int(self.recorder.done_rounds.min()) >= signal_after_rounds:
            os.kill(os.getpid(), signal.SIGINT)
        return out

    fused_loop.FusedTrainingLoop.play = slow_play


def test_fused_loop_interrupted_then_resumed_equals_uninterrupted(tmp_path, reference, monkeypatch):
    import paltorch.loops.fused_loop as fused_loop

    monkeypatch.setattr(fused_loop, "_MAX_TURNS", fused_loop._MAX_TURNS)
    monkeypatch.setattr(fused_loop.FusedTrainingLoop, "play", fused_loop.FusedTrainingLoop.play)
    _slow_fused_calls(7, 0.0, signal_after_rounds=2)
    extra = {"opponent": {"name": "learning"}, "commander": {"name": "FN"}}
    with pytest.raises(RunInterrupted, match="resume=true continues it"):
        run(config(tmp_path, **extra))
    status = read_status(tmp_path)
    assert status["status"] == "interrupted" and status["loop"] == "fused" and 2 <= status["rounds_done_min"] < 6
    monkeypatch.undo()
    result = run(config(tmp_path, resume=True, **extra))
    assert result.resumed
    assert_same(results(tmp_path), results(reference))
    assert ed_curve(tmp_path) == ed_curve(reference)


def _kill_after_two_rounds(code: str, run_dir: Path) -> None:
    """Runs ``python -c code`` and SIGKILLs it once its run in ``run_dir`` reports two rounds done."""
    proc = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        status = read_status(run_dir)
        if status and status.get("rounds_done_min", 0) >= 2:
            break
        time.sleep(0.02)
    proc.kill()
    proc.wait()


@pytest.mark.slow
@pytest.mark.parametrize("loop", ["torchrl", "fused"])
def test_killed_run_resumes_from_its_last_checkpoint(tmp_path, reference, loop):
    """SIGKILL (no clean stop): no results, a loadable checkpoint, and resume gives the same numbers."""
    root = str(Path(__file__).resolve().parents[1])
    code = (
        f"import sys, pathlib; sys.path.insert(0, {root!r}); from tests.test_training_run import config, "
        "_slow_fused_calls; from paltorch.training import run; _slow_fused_calls(5, 0.02); "
        f"run(config(pathlib.Path({str(tmp_path)!r}), opponent={{'name': 'learning'}}, commander={{'name': 'FN'}}, "
        f"logger={{'checkpoint_minutes': 0.0005}}, training={{'loop': {loop!r}}}))"
    )
    _kill_after_two_rounds(code, tmp_path)
    assert read_status(tmp_path)["status"] == "running"
    assert not (tmp_path / "metrics.npz").exists() and not (tmp_path / "case.json").exists()
    assert load_checkpoint(tmp_path)["tensors"]["recorder/done_rounds"].min() >= 1
    extra = {"opponent": {"name": "learning"}, "commander": {"name": "FN"}, "training": {"loop": loop}}
    run(config(tmp_path, resume=True, **extra))
    assert_same(results(tmp_path), results(reference))
    assert ed_curve(tmp_path) == ed_curve(reference)


def test_batched_equals_separate(tmp_path):
    """Three cases in one batch (2 threads) give exactly the numbers of three separate runs (1 thread)."""
    cases = [
        {"opponent": "static", "commander": "FN"},
        {"opponent": "learning", "gunner": "TS"},
        {"opponent": "static", "driver": "TN"},
    ]
    old = torch.get_num_threads()
    try:
        batched = run(config(tmp_path / "batch", threads=2, experiment={"cases": cases, "name": "three"}))
        names = [c.name for c in batched.cases]
        for i, case in enumerate(cases):
            folder = tmp_path / "alone" / str(i)
            roles = {k: {"name": v} for k, v in case.items() if k != "opponent"}
            alone = run(config(folder, threads=1, opponent={"name": case["opponent"]}, **roles))
            name = alone.cases[0].name
            assert name in names
            assert_same(results(folder), results(tmp_path / "batch" / name))
    finally:
        torch.set_num_threads(old)


def test_a_shorter_battle_is_the_first_rounds_of_a_longer_one(tmp_path, reference):
    """A battle's first rounds do not depend on how many follow (what ``compare_sweeps --rounds`` relies on):
    a 4-round run equals the first 4 rounds of the reference's 6, in every per-round metric."""
    run(config(tmp_path, opponent={"name": "learning"}, commander={"name": "FN"}, experiment={"rounds": 4}))
    short, long = np.load(tmp_path / "metrics.npz"), np.load(reference / "metrics.npz")
    for key in short.files:
        if key != "round":
            per_round = long[key].reshape(2, 6, *long[key].shape[1:])[:, :4]  # [P, Q, ...] rows of 2 x 6 rounds
            assert np.array_equal(short[key].reshape(2, 4, *short[key].shape[1:]), per_round), key


def test_bad_values_name_the_key(tmp_path):
    with pytest.raises(ConfigError, match=r"experiment.rounds must be an integer >= 1, got 0"):
        run(config(tmp_path, experiment={"rounds": 0}))
    with pytest.raises(ConfigError, match=r"experiment.epoch_rounds must be <= experiment.rounds \(6\), got 7"):
        run(config(tmp_path, experiment={"epoch_rounds": 7}))
    with pytest.raises(ConfigError, match=r"commander must be one of \['none', 'TS', 'TN', 'FS', 'FN'\], got 'XX'"):
        run(config(tmp_path, commander={"name": "XX"}))
    with pytest.raises(ConfigError, match=r"training.loop must be one of \['fused', 'torchrl'\] or null, got 'x'"):
        run(config(tmp_path, training={"loop": "x"}))
    with pytest.raises(ConfigError, match="training.loop=fused runs in the compiled engine only"):
        run(config(tmp_path, training={"loop": "fused"}, arena={"backend": "torch"}))
    with pytest.raises(ConfigError, match="commander=FN has no effect with experiment=paper"):
        run(config(tmp_path, commander={"name": "FN"}, experiment={"name": "paper", "cases": [{"opponent": "static"}]}))
    assert not any(tmp_path.iterdir())  # nothing written


def test_a_run_whose_kernels_are_not_cached_says_it_is_compiling(tmp_path, monkeypatch, capsys):
    """One line on stderr when numba's cache lacks the run's first kernels, none when it has them
    (the test session warmed the cache: nothing is cold)."""
    import paltorch.compiled.warmup as warmup
    import paltorch.training as training

    assert warmup.cold_kernels("fused") == set() and warmup.cold_kernels("torchrl") == set()
    run(config(tmp_path / "cached"))
    assert training.COMPILE_NOTICE not in capsys.readouterr().err
    monkeypatch.setattr(warmup, "cold_kernels", lambda loop: {"loop"})
    run(config(tmp_path / "cold"))
    assert capsys.readouterr().err.count(training.COMPILE_NOTICE) == 1


DQN = {"name": "dqn", "alpha": None, "epsilon": 0.05, "epsilon_start": 1.0, "epsilon_turns": 200, "lr": 1e-3,
       "hidden": [16], "share": "team", "batch_size": 8, "buffer_size": 300, "update_every": 2, "updates": 1,
       "warmup": 20, "tau": 0.05, "discount": "action", "double_dqn": False}  # fmt: skip
PPO = {"name": "ppo", "alpha": None, "epsilon": None, "lr": 1e-3, "hidden": [16], "share": "robot", "rollout_turns": 30,
       "epochs": 2, "clip_epsilon": 0.2, "gae_lambda": 0.95, "entropy_coef": 0.01, "critic_coef": 0.5,
       "discount": "action"}  # fmt: skip
NEURAL = {"dqn": DQN, "ppo": PPO}


def neural_results(folder: Path) -> dict:
    m = np.load(folder / "metrics.npz")
    out = {k: m[k] for k in m.files}
    out.update({f"net_{k}": v.numpy() for k, v in torch.load(folder / "networks.pt", weights_only=True).items()})
    return out


def neural_config(out: Path, learner: str, **extra) -> TrainConfig:
    return config(out, opponent={"name": "learning"}, commander={"name": "FN"}, learner=NEURAL[learner],
                  env={"observation": "features"}, **extra)  # fmt: skip


@pytest.fixture(scope="module", params=["dqn", "ppo"])
def neural_reference(request, tmp_path_factory) -> tuple[str, Path]:
    """An uninterrupted run (features) of the small learning-opponent case with each neural learner."""
    out = tmp_path_factory.mktemp(f"{request.param}_reference")
    run(neural_config(out, request.param))
    return request.param, out


def test_a_neural_run_writes_its_files(neural_reference):
    """metrics.npz, networks.pt (no Q-tables), TensorBoard curves (the base and adjusted rewards among them)
    and a checkpoint holding the networks' optimiser."""
    _, reference = neural_reference
    for name in ("metrics.npz", "networks.pt", "case.json", "checkpoint.pt"):
        assert (reference / name).is_file(), name
    assert not (reference / "qtables.pt").exists()
    assert len(ed_curve(reference)) == 6
    acc = EventAccumulator(str(reference), size_guidance={"scalars": 0})
    acc.Reload()
    base, adjusted = (sum(e.value for e in acc.Scalars(f"reward/{k}/commander")) for k in ("base", "adjusted"))
    assert base != adjusted  # the FN commanders' Eq. 3 bonus, logged beside the base reward it scales
    assert {"reward/base/driver", "reward/adjusted/gunner"} <= set(acc.Tags()["scalars"])
    state = load_checkpoint(reference)
    assert int(state["tensors"]["learner/_buffers.gradient_steps"]) > 0  # it learned
    assert any(k.startswith("learner/optimizer_state/") for k in state["tensors"])


@pytest.mark.slow
def test_a_neural_run_repeats_bit_for_bit(tmp_path, neural_reference):
    """The same seed and config: the same metrics.npz and networks, bit for bit."""
    learner, reference = neural_reference
    run(neural_config(tmp_path, learner))
    assert_same(neural_results(tmp_path), neural_results(reference))


@pytest.mark.slow
def test_a_killed_neural_run_resumes_to_the_same_numbers(tmp_path, neural_reference):
    """SIGKILL during a run; resume from its last checkpoint (networks, Adam, the replay memory or the rollout
    under way, the streams) gives the uninterrupted run's metrics and networks, bit for bit."""
    learner, reference = neural_reference
    root = str(Path(__file__).resolve().parents[1])
    code = (
        f"import sys, pathlib; sys.path.insert(0, {root!r}); from tests.test_training_run import neural_config; "
        "from paltorch.training import run; "
        f"run(neural_config(pathlib.Path({str(tmp_path)!r}), {learner!r}, logger={{'checkpoint_minutes': 0.0005}}))"
    )
    _kill_after_two_rounds(code, tmp_path)
    assert read_status(tmp_path)["status"] == "running"
    assert not (tmp_path / "metrics.npz").exists()
    run(neural_config(tmp_path, learner, resume=True))
    assert_same(neural_results(tmp_path), neural_results(reference))
    assert ed_curve(tmp_path) == ed_curve(reference)


def test_a_neural_run_is_not_exported_to_robocode(neural_reference):
    """The Java PAL robot plays Q-tables: a neural run's folder is refused in one line."""
    from paltorch.robocode.export import ExportError, read_case

    with pytest.raises(ExportError, match=r"a neural learner's run \(networks.pt\); the Java PAL robot plays Q-tables"):
        read_case(neural_reference[1])
