"""``scripts/train.py`` and ``scripts/report.py`` end to end, in subprocesses (real Hydra, launchers,
TensorBoard files): a single run, multiruns (basic, joblib, submitit_local), experiment=paper equal to
the paper24 sweep, the report on the sweep, and one-line errors for bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf
from PIL import Image
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from paltorch.config_store import register_configs
from paltorch.training import run
from tests.cli_runs import run_many

ROOT = Path(__file__).resolve().parents[1]
TRAIN = [sys.executable, str(ROOT / "scripts" / "train.py")]
REPORT = [sys.executable, str(ROOT / "scripts" / "report.py")]


# The end-of-run TensorBoard images and battle clip (tested in tests/metrics/test_tensorboard.py and
# tests/test_replay_script.py) cost seconds per case; the runs here that check other things skip them.
NO_PICTURES = ["logger.qtable_images=false", "logger.battle_clip=false"]


def sh(cmd: list[str], timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)


def case_dirs(folder: Path) -> dict[str, Path]:
    return {p.parent.name: p.parent for p in folder.rglob("case.json")}


@pytest.fixture(scope="session")
def paper24_sweep(tmp_path_factory) -> Path:
    """``-m +sweep=paper24 debug=fast`` with the joblib launcher (2 workers)."""
    root = tmp_path_factory.mktemp("multirun")
    out = sh([*TRAIN, "-m", "+sweep=paper24", "debug=fast", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
              *NO_PICTURES, f"multirun_root={root}"], timeout=900)  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    return root / "paper24" / "seed0"


@pytest.mark.slow
def test_paper24_sweep_writes_24_readable_case_folders(paper24_sweep):
    dirs = case_dirs(paper24_sweep)
    assert len(dirs) == 24 and "static-C_FN-D_none-G_none" in dirs and "learning-C_none-D_none-G_TS" in dirs
    assert (paper24_sweep / "multirun.yaml").is_file()
    status = json.loads((dirs["static-C_FN-D_none-G_none"] / "run.json").read_text())
    assert status["status"] == "finished" and status["torch_threads"] == 1  # joblib: one torch thread per job
    assert list(dirs["static-C_FN-D_none-G_none"].glob("events.out.tfevents.*"))


@pytest.mark.slow
def test_experiment_paper_equals_the_sweep(paper24_sweep, tmp_path):
    out = sh([*TRAIN, "experiment=paper", "debug=fast", *NO_PICTURES, f"output_root={tmp_path}"])
    assert out.returncode == 0, out.stderr[-3000:]
    batched = case_dirs(tmp_path / "paper" / "seed0")
    separate = case_dirs(paper24_sweep)
    assert sorted(batched) == sorted(separate)
    for name, folder in batched.items():
        a, b = np.load(folder / "metrics.npz"), np.load(separate[name] / "metrics.npz")
        for key in a.files:
            assert np.array_equal(a[key], b[key]), (name, key)
        qa, qb = torch.load(folder / "qtables.pt"), torch.load(separate[name] / "qtables.pt")
        assert all(torch.equal(qa[k], qb[k]) for k in qa), name


@pytest.mark.slow
def test_report_on_the_sweep(paper24_sweep, tmp_path):
    out = sh([*REPORT, str(paper24_sweep), "--out", str(tmp_path)])
    assert out.returncode == 0, out.stderr
    for k in range(4, 10):
        png = tmp_path / f"fig{k}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    text = (tmp_path / "report.md").read_text()
    assert "ANOVA" in text and "Welch" in text and "static-C_FN-D_none-G_none" in text


@pytest.mark.slow
def test_single_run_and_tensorboard_files(tmp_path):
    out = sh([*TRAIN, "debug=fast", "commander=FN", f"hydra.run.dir={tmp_path}"])
    assert out.returncode == 0, out.stderr[-3000:]
    assert "static-C_FN-D_none-G_none: last-epoch team ED" in out.stdout
    assert f"tensorboard --logdir {tmp_path}" in out.stdout and f"scripts/report.py {tmp_path}" in out.stdout
    for name in ("case.json", "metrics.npz", "qtables.pt", "checkpoint.pt", "run.json", ".hydra/config.yaml"):
        assert (tmp_path / name).exists(), name
    assert len(list(tmp_path.glob("events.out.tfevents.*"))) == 2  # curves + the hparams session


@pytest.mark.slow
@pytest.mark.parametrize("launcher", ["basic", "submitit_local"])
def test_multirun(tmp_path, launcher):
    extra = ["hydra/launcher=submitit_local", "hydra.launcher.timeout_min=10"] if launcher != "basic" else []
    out = sh([*TRAIN, "-m", "debug=fast", "commander=FN,TS", "opponent=learning", *NO_PICTURES, f"multirun_root={tmp_path}",
              *extra])  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    assert sorted(case_dirs(tmp_path)) == ["learning-C_FN-D_none-G_none", "learning-C_TS-D_none-G_none"]


BAD_INPUT = [
    (["commander=XX"], "error: commander=XX: allowed values are FN, FS, TN, TS, none"),
    (["rounds=0"], "error: rounds is not a config key; did you mean experiment.rounds?"),
    (["experiment.rounds=0"], "error: experiment.rounds must be an integer >= 1, got 0"),
    (["experiment.epoch_rounds=9"], "error: experiment.epoch_rounds must be <= experiment.rounds (4), got 9"),
    (["resume=/nonexistent/run"], "error: resume: '/nonexistent/run' is not a paltorch run folder"),
    (["arena.backend=jax"], "error: arena.backend must be one of ['numba', 'torch', 'pymunk'], got 'jax'"),
    (["arena.backend=numba", "arena.device=cuda"], "error: arena.device='cuda' but this torch has no CUDA"),
    (["arena.device=gpu"], "error: arena.device must be a torch device such as 'cpu' or 'cuda', got 'gpu'"),
    (["arena.dtype=float32"], "error: arena.backend=numba computes in float64 only"),
    (["training.loop=jit"], "error: training.loop must be one of ['fused', 'torchrl'] or null, got 'jit'"),
    (["arena.backend=torch", "training.loop=fused"], "error: training.loop=fused runs in the compiled engine only"),
    (["learner=sarsa"], "error: learner=sarsa: allowed values are default, dqn, ppo, tabular"),
    (["learner.lr=0.01"], "error: learner.lr is a key of the neural learners (learner=dqn/ppo); the tabular learner takes"),
    (["learner=dqn", "env.observation=pixels"], "error: env.observation must be one of ['table2', 'features'], got 'pixels'"),
    (["learner=dqn", "learner.batch_size=0"], "error: learner.batch_size must be an integer >= 1, got 0"),
    (["learner=dqn", "learner.alpha=0.2"], "error: learner.alpha is the tabular learner's step size; learner=dqn takes learner.lr"),
    (["learner=dqn", "training.loop=fused"], "error: training.loop=fused compiles the tabular learner into the engine"),
    (["env.observation=features"], "error: env.observation=features is the neural learners' input"),
    (["learner=dqn", "learner.device=tpu"], "error: learner.device must be one of ['cpu', 'cuda', 'cuda:N'], got 'tpu'"),
    (["learner=ppo", "learner.device=cuda:99"], "error: learner.device=cuda:99: torch sees"),
    (
        ["commander.robots=[FN,XX,TS,TS,TS]"],
        "error: commander.robots[1] must be a personality (none, TS, TN, FS, FN), "
        "a vector [A_S, A_N, A_T, A_F] of numbers >= 0, or a list of 5",
    ),
    (["commander.A=[0,1,0]"], "error: commander.A must be a vector of 4 numbers (A_S, A_N, A_T, A_F), got [0, 1, 0]"),
    (["gunner.A=[0,-1,0,1]"], "error: gunner.A must have entries >= 0 (A_S, A_N, A_T, A_F), got [0, -1, 0, 1]"),
    (
        ["commander.robots=[FN,TS]"],
        "error: commander.robots must list one personality per robot of the team (5), got 2",
    ),
    (["tallies.driver=[[1,0,0,1]]"], "error: tallies.driver must be 5 rows (one per action) of 4 numbers [S, N, T, F]"),
    (
        ["opponent.commander=TS"],
        "error: opponent.commander=TS: the static opponent (MyFirstTeam) is scripted and has "
        "no agents to give a personality; use opponent=learning",
    ),
]


@pytest.fixture(scope="module")
def bad_input_runs(tmp_path_factory) -> list[tuple]:
    """``scripts/train.py debug=fast <args>`` for every BAD_INPUT, forked from one interpreter (tests/cli_runs.py):
    (the run, its hydra.run.dir) per case."""
    root = tmp_path_factory.mktemp("bad_input")
    run_dirs = [root / str(k) / "run" for k in range(len(BAD_INPUT))]
    argvs = [["debug=fast", f"hydra.run.dir={d}", *args] for d, (args, _) in zip(run_dirs, BAD_INPUT, strict=True)]
    runs = run_many("scripts/train.py", argvs, preload=("hydra", "paltorch.cli", "paltorch.config_store",
                                                        "paltorch.training"))  # fmt: skip
    return list(zip(runs, run_dirs, strict=True))


@pytest.mark.slow
@pytest.mark.parametrize("k", range(len(BAD_INPUT)), ids=[" ".join(a) for a, _ in BAD_INPUT])
def test_bad_input_is_one_line(bad_input_runs, k):
    (out, run_dir), message = bad_input_runs[k], BAD_INPUT[k][1]
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), out.stderr
    assert not (run_dir / "metrics.npz").exists() and not (run_dir / "run.json").exists()


def test_report_on_an_empty_folder_is_one_line(tmp_path):
    out = sh([*REPORT, str(tmp_path)])
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and str(tmp_path) in out.stderr


def _compose_run(out: Path, overrides: list[str]):
    register_configs()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[*overrides, "debug=fast", f"out_dir={out}", "logger.qtable_images=false",
                                           "logger.battle_clip=false"])  # fmt: skip
    return run(OmegaConf.to_object(cfg))


def _ed_curve(folder: Path) -> list[tuple[int, float]]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    acc = EventAccumulator(str(folder), size_guidance={"scalars": 0})
    acc.Reload()
    return [(e.step, e.value) for e in acc.Scalars("ed/team")]


@pytest.mark.parametrize("experiment", ["single", "paper", "study1", "study2", "future_work"])
def test_both_training_loops_give_the_same_numbers(tmp_path, experiment):
    """Every experiment runs with debug=fast and writes its cases; ``training.loop=fused`` and ``torchrl``
    give the same metrics.npz, Q-tables and TensorBoard ed/team curves, bit for bit."""
    runs = {}
    for loop in ("fused", "torchrl"):
        runs[loop] = _compose_run(tmp_path / loop, [f"experiment={experiment}", f"training.loop={loop}"])
        status = json.loads((tmp_path / loop / "run.json").read_text())
        assert status["loop"] == loop and status["backend"] == "numba"
    fused, torchrl = ({str(p.parent.relative_to(tmp_path / loop)): p.parent for p in (tmp_path / loop).rglob("case.json")}
                      for loop in ("fused", "torchrl"))  # fmt: skip
    assert sorted(fused) == sorted(torchrl) and len(fused) == len(runs["fused"].cases)
    assert len(fused) == {"single": 1, "paper": 24, "study1": 12, "study2": 12, "future_work": 16}[experiment]
    for name, folder in fused.items():
        a, b = np.load(folder / "metrics.npz"), np.load(torchrl[name] / "metrics.npz")
        assert sorted(a.files) == sorted(b.files)
        for key in a.files:
            assert np.array_equal(a[key], b[key]), (name, key)
        qa, qb = torch.load(folder / "qtables.pt"), torch.load(torchrl[name] / "qtables.pt")
        assert all(torch.equal(qa[k], qb[k]) for k in qa), name
        assert _ed_curve(folder) == _ed_curve(torchrl[name]), name


@pytest.mark.slow
@pytest.mark.parametrize("learner", ["dqn", "ppo"])
def test_a_neural_learner_runs_from_the_command_line(tmp_path, learner):
    """``scripts/train.py learner=<dqn|ppo> debug=fast``: metrics, TensorBoard events with the battle
    clip, a checkpoint and the networks; ``scripts/replay.py`` draws a round the networks play."""
    out = sh([*TRAIN, f"learner={learner}", "debug=fast", "logger.qtable_images=false", f"hydra.run.dir={tmp_path}"])
    assert out.returncode == 0, out.stderr[-3000:]
    for name in ("metrics.npz", "checkpoint.pt", "networks.pt", "case.json", "run.json"):
        assert (tmp_path / name).is_file(), name
    assert json.loads((tmp_path / "case.json").read_text())["learner"]["name"] == learner
    acc = EventAccumulator(str(tmp_path), size_guidance={"images": 0})
    acc.Reload()
    assert "battle/replay" in acc.Tags()["images"] and "reward/base/commander" in acc.Tags()["scalars"]
    assert f"tensorboard --logdir {tmp_path}" in out.stdout and f"scripts/replay.py {tmp_path}" in out.stdout
    gif = tmp_path / "round.gif"
    replay = sh([sys.executable, str(ROOT / "scripts" / "replay.py"), str(tmp_path), "--replication", "1",
                 "--max-turns", "20", "--size", "100", "--out", str(gif)])  # fmt: skip
    assert replay.returncode == 0, replay.stderr[-3000:]
    assert Image.open(gif).n_frames >= 5 and "replication 1" in replay.stdout
