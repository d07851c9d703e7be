"""``scripts/tune.py`` and ``scripts/train.py experiment=crossplay`` end to end (real Hydra): the
issue's command lines, the presets, and one-line errors for bad input (forks of one process)."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from paltorch.config_store import register_configs
from paltorch.tune.settings import TuneConfig
from paltorch.tune.study import check
from tests.cli_runs import run_many

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
PRELOAD = ("hydra", "optuna", "paltorch.cli", "paltorch.config_store", "paltorch.training", "paltorch.tune.study")


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """The issue's two command lines."""
    out = tmp_path_factory.mktemp("tune")
    study = run_many("scripts/tune.py", [["debug=fast", "tune.trials=4", f"hydra.run.dir={out / 'study'}"]],
                     preload=PRELOAD)  # fmt: skip
    crossplay = run_many("scripts/train.py", [["experiment=crossplay", "debug=fast", "logger.qtable_images=false",
                                               "logger.battle_clip=false", f"hydra.run.dir={out / 'crossplay'}"]],
                         preload=PRELOAD)  # fmt: skip
    return out, {"study": study[0], "crossplay": crossplay[0]}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Bad input, each its own fork."""
    out = tmp_path_factory.mktemp("tune")
    bad = {
        "unknown key": ["+tune.space.tactics.fire_pwr=[1,2]"],
        "empty space": ["~tune.space.commander", "~tune.space.driver", "~tune.space.gunner"],
        "no trials": ["tune.trials=0"],
        "unknown objective": ["tune.objectives=[team_ed,score]"],
        "unknown preset": ["tune=nope"],
        "bad storage": ["tune.storage=nowhere"],
        "personalities in an experiment": ["experiment=study2"],
    }
    results = {}
    argvs = [["debug=fast", f"hydra.run.dir={out / 'bad' / str(k)}", *a] for k, a in enumerate(bad.values())]
    for name, r in zip(bad, run_many("scripts/tune.py", argvs, preload=PRELOAD), strict=True):
        results[name] = r
    one = run_many("scripts/train.py", [["experiment=crossplay", "debug=fast", "experiment.teams=[{commander: FN}]",
                                         f"hydra.run.dir={out / 'bad' / 'crossplay'}"]], preload=PRELOAD)  # fmt: skip
    results["one team"] = one[0]
    return out, results


@pytest.mark.slow
def test_a_tiny_study_from_the_command_line(good):
    out, results = good
    r = results["study"]
    assert r.returncode == 0, r.stderr[-2000:]
    folder = out / "study"
    for name in ("study.db", "trials.csv", "best_overrides.txt", "history.png", "importances.png", "rerun.csv"):
        assert (folder / name).is_file(), name
    with open(folder / "trials.csv") as f:
        assert len(list(csv.DictReader(f))) == 4
    best = (folder / "best_overrides.txt").read_text().splitlines()[-1]
    assert best.startswith("debug=fast commander=") and "tune." not in best
    assert "best trial" in r.stdout and "optuna-dashboard sqlite:///" in r.stdout


@pytest.mark.slow
def test_a_crossplay_from_the_command_line(good):
    out, results = good
    r = results["crossplay"]
    assert r.returncode == 0, r.stderr[-2000:]
    with open(out / "crossplay" / "crossplay.csv") as f:
        assert len(list(csv.DictReader(f))) == 20  # 5 teams: 20 ordered pairs
    assert (out / "crossplay" / "crossplay.png").is_file() and (out / "crossplay" / "ranking.csv").is_file()


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("unknown key", "error: tune.space: unknown key 'tactics.fire_pwr'; allowed: commander"),
        ("empty space", "error: tune.space is empty"),
        ("no trials", "error: tune.trials must be an integer >= 1, got 0"),
        ("unknown objective", "error: tune.objectives: unknown objective 'score'; allowed: ['team_ed'"),
        ("unknown preset", "error: tune=nope: allowed values are grid_roles, robots, roles, tactics, vectors"),
        ("bad storage", "error: tune.storage must be null (study.db in the run folder), journal"),
        ("personalities in an experiment", "error: tune.space.commander: a personality search starts from one case"),
        ("one team", "error: experiment.teams must list at least 2 teams for a crossplay, got 1"),
    ],
)
@pytest.mark.slow  # the same errors in-process: tests/tune/test_space.py
def test_bad_input_is_one_line_and_writes_no_study(runs, name, message):
    out, results = runs
    r = results[name]
    assert r.returncode == 2, r.stderr[-2000:]
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and r.stderr.startswith(message), r.stderr
    assert not list((out / "bad").rglob("study.db")) and not list((out / "bad").rglob("run.json"))


@pytest.mark.parametrize("preset", ["roles", "grid_roles", "robots", "vectors", "tactics"])
def test_every_preset_composes_and_validates(preset):
    register_configs(CONF, TuneConfig)
    GlobalHydra.instance().clear()
    extra = ["experiment=study2"] if preset == "tactics" else []
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("tuning", overrides=[f"tune={preset}", "out_dir=unused", *extra])
    typed = OmegaConf.to_object(cfg)
    params, objectives = check(typed)
    assert typed.tune.name == preset and params and objectives
    assert cfg.run_name == f"tune-{preset}"


@pytest.mark.slow
def test_multirun_jobs_share_one_study_in_one_folder(tmp_path):
    """The cluster recipe on one machine: Hydra multirun jobs (joblib here, submitit_slurm there) with
    tune.worker=0,1 share run_name, so one sweep subfolder and one journal study."""
    args = ["-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "tune.storage=journal", "resume=true",
            "tune.worker=0,1", "debug=fast", "tune.trials=6", "tune.batch=1", "tune.rerun.top=0",
            f"multirun_root={tmp_path}"]  # fmt: skip
    out = subprocess.run([sys.executable, str(ROOT / "scripts" / "tune.py"), *args], capture_output=True, text=True,
                         cwd=ROOT, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    (folder,) = [p.parent for p in tmp_path.rglob("study.journal")]
    with open(folder / "trials.csv") as f:
        assert len(list(csv.DictReader(f))) == 6
    assert out.stdout.count("6 trials in") == 2
