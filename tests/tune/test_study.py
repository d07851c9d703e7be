"""``paltorch.tune.study``: a tiny study's files, its repeatability, the fresh-seed re-run, its resume
after SIGKILL, and two processes sharing one study (real Optuna storages, real training runs)."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from paltorch.config import TrainConfig
from paltorch.training import run
from paltorch.tune.settings import TuneConfig
from paltorch.tune.study import run_study

ROOT = Path(__file__).resolve().parents[2]
TUNE = [sys.executable, str(ROOT / "scripts" / "tune.py")]
TINY = {
    "experiment": {"replications": 2, "rounds": 4, "epoch_rounds": 2},
    "arena": {"max_round_turns": 60},
    "logger": {"progress": False},
}
SPACE = {"commander": ["none", "TS", "FN"], "driver": ["none", "FS"], "gunner": ["none", "TN"]}


def tiny(out: Path, **tune) -> TuneConfig:
    values = {**TINY, "out_dir": str(out), "tune": {"space": SPACE, "trials": 3, "batch": 2, **tune}}
    return TuneConfig.from_dict(values)


def rows(path: Path) -> list[dict]:
    with open(path) as f:
        return list(csv.DictReader(f))


def load(folder: Path, storage: str | None = None):
    if storage == "journal":
        from optuna.storages.journal import JournalFileBackend, JournalStorage

        where = JournalStorage(JournalFileBackend(str(folder / "study.journal")))
    else:
        where = f"sqlite:///{folder / 'study.db'}"
    return optuna.load_study(study_name="paltorch", storage=where)


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("study")
    result = run_study(tiny(out, rerun={"top": 2, "replications": 3}), ["debug=fast"])
    assert result.complete == 3 and result.played_here == 3
    return out


def test_a_tiny_study_writes_its_files(study):
    for name in ("study.db", "trials.csv", "best_overrides.txt", "history.png", "importances.png", "rerun.csv"):
        assert (study / name).is_file(), name
    table = rows(study / "trials.csv")
    assert [r["number"] for r in table] == ["0", "1", "2"]
    assert set(table[0]) >= {"commander", "driver", "gunner", "team_ed", "team_ed_se", "battles"}
    assert all(r["battles"] == "2" for r in table)
    trials = load(study).trials
    assert [t.state.name for t in trials] == ["COMPLETE"] * 3
    lines = (study / "best_overrides.txt").read_text().splitlines()
    best = max(table, key=lambda r: float(r["team_ed"]))
    assert lines[-1] == f"debug=fast commander={best['commander']} driver={best['driver']} gunner={best['gunner']}"
    for n in range(3):  # one TensorBoard hparams row per trial
        acc = EventAccumulator(str(study / "tensorboard" / f"trial_{n:05d}"))
        acc.Reload()
        assert "_hparams_/session_start_info" in acc.PluginTagToContent("hparams")
        assert acc.Scalars("hparam/team_ed")[0].value == pytest.approx(float(rows(study / "trials.csv")[n]["team_ed"]))


def test_a_trial_is_the_training_run_of_its_overrides(study, tmp_path):
    """The search's number of the best trial is what scripts/train.py gives for its line, bit for bit."""
    best = max(rows(study / "trials.csv"), key=lambda r: float(r["team_ed"]))
    cfg = TrainConfig.from_dict({**TINY, "out_dir": str(tmp_path / "again"), "logger": {"progress": False,
                                 "tensorboard": False}, **{r: {"name": best[r]} for r in ("commander", "driver", "gunner")}})  # fmt: skip
    assert repr(run(cfg).cases[0].last_epoch_ed) == best["team_ed"]


@pytest.mark.slow
def test_the_same_seed_gives_the_same_trials(study, tmp_path):
    again = run_study(tiny(tmp_path, rerun={"top": 0}), ["debug=fast"])
    assert again.complete == 3
    assert (tmp_path / "trials.csv").read_text() == (study / "trials.csv").read_text()
    seed1 = tiny(tmp_path / "seed1", rerun={"top": 0})
    seed1.seed = 1
    other = run_study(seed1, [])
    assert other.complete == 3 and (tmp_path / "seed1" / "trials.csv").read_text() != (study / "trials.csv").read_text()


def test_the_rerun_plays_the_best_on_a_fresh_seed_against_the_baseline(study, tmp_path):
    table = rows(study / "rerun.csv")
    assert [r["entry"] for r in table] == [f"trial {r['trial']}" for r in table[:2]] + ["baseline 0"]
    assert json.loads((study / "rerun.json").read_text())["seed"] == 1
    assert table[-1]["entry"] == "baseline 0" and table[-1]["overrides"] == "no personality"
    assert all(r["seed"] == "1" and r["replications"] == "3" for r in table)
    ranked = sorted(rows(study / "trials.csv"), key=lambda r: -float(r["team_ed"]))
    assert [r["trial"] for r in table[:2]] == [r["number"] for r in ranked[:2]]
    for r in table[:2]:
        assert 0.0 <= float(r["welch_p"]) <= 1.0 and r["search_team_ed"] != r["team_ed"]
    assert table[-1]["welch_p"] == "nan"
    # the baseline's re-run number is the training run of no personality on the fresh seed
    cfg = TrainConfig.from_dict({**TINY, "seed": 1, "out_dir": str(tmp_path / "b"), "logger": {"progress": False,
                                 "tensorboard": False}, "experiment": {**TINY["experiment"], "replications": 3}})  # fmt: skip
    assert float(table[-1]["team_ed"]) == pytest.approx(run(cfg).cases[0].last_epoch_ed, abs=1e-12)


@pytest.mark.slow
def test_vectors_and_tactics_with_two_objectives_give_a_pareto_front(tmp_path):
    """Continuous vectors (team keys, batched) beside a tactics key (one run per value), two objectives."""
    space = {"commander": {"A": {"low": 0.0, "high": 2.0}}, "tactics": {"fire_power": [2.0, 3.0]}}
    result = run_study(tiny(tmp_path, space=space, trials=4, batch=4, objectives=["team_ed", "ed_difference"],
                            rerun={"top": 0}), [])  # fmt: skip
    assert result.complete == 4 and (tmp_path / "pareto.png").is_file()
    table = rows(tmp_path / "trials.csv")
    assert {f"commander.A[{i}]" for i in range(4)} <= set(table[0]) and "ed_difference_se" in table[0]
    powers = {r["tactics.fire_power"] for r in table}
    folders = {r["folder"] for r in table}
    assert len(folders) == len(powers)  # the trials of one batch share a run per tactics value
    for r in table:  # the folder's run played this trial's fire power
        info = json.loads(next((tmp_path / r["folder"]).rglob("case.json")).read_text())
        assert repr(info["tactics"]["fire_power"]) == r["tactics.fire_power"]
    lines = [x for x in (tmp_path / "best_overrides.txt").read_text().splitlines() if not x.startswith("#")]
    assert len(lines) == len(result.best) >= 1 and all(x.startswith("commander.A=[") for x in lines)


def tune_args(folder: Path, *extra: str) -> list[str]:
    """A study of 4 trials in batches of 2 whose runs take seconds each (1500 short rounds)."""
    return [*TUNE, "debug=fast", f"hydra.run.dir={folder}", "tune.rerun.top=1", "experiment.rounds=1500",
            "experiment.epoch_rounds=500", "tune.trials=4", "tune.batch=2", "logger.checkpoint_minutes=0.01", *extra]  # fmt: skip


def wait_for(path: Path, proc: subprocess.Popen, timeout: float = 300) -> None:
    end = time.monotonic() + timeout
    while not path.is_file():
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else proc.returncode
        assert time.monotonic() < end, f"{path} did not appear"
        time.sleep(0.05)


@pytest.mark.slow
def test_a_study_killed_with_sigkill_resumes_to_the_same_trials(tmp_path):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    subprocess.run(tune_args(whole), check=True, capture_output=True, cwd=ROOT, timeout=600)
    proc = subprocess.Popen(tune_args(killed), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=ROOT, text=True)
    wait_for(killed / "trials" / "00002" / "checkpoint.pt", proc)  # the second batch has started
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    states = [t.state.name for t in load(killed).trials]
    assert states == ["COMPLETE", "COMPLETE", "RUNNING", "RUNNING"]
    first = (killed / "trials" / "00000" / "run.json").read_text()
    out = subprocess.run(tune_args(killed, "resume=true"), capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "4 trials in" in out.stdout and "(2 played here" in out.stdout
    assert (killed / "trials" / "00000" / "run.json").read_text() == first  # not played again
    assert (killed / "trials.csv").read_text() == (whole / "trials.csv").read_text()
    assert (killed / "rerun.csv").read_text() == (whole / "rerun.csv").read_text()
    assert [t.state.name for t in load(killed).trials] == ["COMPLETE"] * 4


@pytest.mark.slow
def test_two_processes_finish_one_study_between_them(tmp_path):
    folder = tmp_path / "shared"
    args = tune_args(folder, "tune.storage=journal", "resume=true", "tune.trials=6", "tune.batch=1",
                     "experiment.rounds=300", "experiment.epoch_rounds=100")  # fmt: skip
    procs = [
        subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT, text=True) for _ in range(2)
    ]
    outs = [p.communicate(timeout=600) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-2000:] for o in outs]
    trials = load(folder, "journal").trials
    complete = [t for t in trials if t.state.name == "COMPLETE"]
    assert len(complete) == 6
    assert all(t.user_attrs.get("over_budget") for t in trials if t.state.name != "COMPLETE")
    played = [t for t in complete if "same_as" not in t.user_attrs]
    folders = [t.user_attrs["folder"] for t in played]
    assert len(set(folders)) == len(folders) == len({t.number for t in played})  # batch = 1: a folder per trial
    assert {f.name for f in (folder / "trials").iterdir()} == {f.split("/")[1] for f in folders}
    assert len({t.user_attrs["worker"] for t in complete}) == 2  # both processes played
    assert len(rows(folder / "trials.csv")) == 6


def test_a_trial_another_process_has_just_asked_is_neither_stale_nor_ignored(monkeypatch):
    """Between ``study.ask()`` and recording its ``worker``, a trial is RUNNING with no owner: a second
    process must wait for it (not finish early) and must not resume it as stale."""
    from paltorch.tune import study as study_module

    study = optuna.create_study()
    study.ask()
    (unclaimed,) = study.trials
    assert study_module._just_asked(unclaimed)
    monkeypatch.setattr(study_module, "CLAIM_SECONDS", 0.0)  # long after the ask: stale
    assert not study_module._just_asked(unclaimed)
    monkeypatch.undo()
    claimed = study.ask()
    claimed.set_user_attr("worker", "elsewhere:1")
    assert not study_module._just_asked(study.trials[1])
