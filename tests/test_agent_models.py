"""Agent models as config, end to end: the paper's numbers unchanged, mixed teams, vectors, a learning
opponent's personalities and custom tallies, each the same in both loops; the three documented
command lines; a user's personality file; one-line errors (real Hydra, real runs)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from paltorch.config import ConfigError, TrainConfig, validate
from paltorch.config_store import register_configs
from paltorch.training import run
from tests.cli_runs import run_many

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
GOLDEN = ROOT / "tests" / "data" / "golden" / "paper24_debug_fast.npz"
QUIET = ["logger.qtable_images=false", "logger.battle_clip=false", "logger.tensorboard=false"]


def typed(*overrides: str, conf: Path = CONF) -> TrainConfig:
    register_configs(conf)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        cfg = compose("config", overrides=["out_dir=unused", "debug=fast", *QUIET, *overrides])
    return OmegaConf.to_object(cfg)


def results(folder: Path) -> dict[str, np.ndarray]:
    """Every case's metrics.npz arrays and Q-tables below ``folder``, keyed ``<case>/<array>``."""
    out = {}
    for meta in sorted(folder.rglob("case.json")):
        name = json.loads(meta.read_text())["name"]
        with np.load(meta.parent / "metrics.npz") as m:
            out.update({f"{name}/{k}": m[k] for k in m.files})
        out.update({f"{name}/q_{k}": v.numpy() for k, v in torch.load(meta.parent / "qtables.pt").items()})
    return out


def assert_same(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize(("overrides", "folder"), [(["experiment=paper"], "paper"), ([], "single")])
def test_the_paper_cases_give_the_numbers_of_before(tmp_path, overrides, folder):
    """The 24 cases of ``experiment=paper debug=fast`` and the default case, captured with the code before
    agent models became data (``tests/data/golden``): the same metrics and Q-tables, bit for bit."""
    cfg = typed(*overrides, f"out_dir={tmp_path}")
    run(cfg)
    with np.load(GOLDEN) as g:
        golden = {k: g[k] for k in g.files}
    got = results(tmp_path)
    names = {k.split("/")[0] for k in got}
    assert len(names) == (24 if folder == "paper" else 1)
    assert_same(got, {k: v for k, v in golden.items() if k.split("/")[0] in names})


CASES = [
    {"opponent": "static", "commander": ["FN", "TS", "TS", "TS", "TS"], "driver": "TN"},  # a mixed team
    {"opponent": "static", "gunner": [0.25, 1.5, 0, 2.75]},  # a user's vector, non-integer
    {"opponent": "learning", "opponent_commander": "TS", "opponent_gunner": ["FN", "none", "none", "none", "FS"]},
]
CUSTOM_TALLIES = ["tallies.name=custom", "tallies.commander=[[0,0,0,2],[0,0,0,0],[1,0,0,0],[0,0.5,0,0]]"]


@pytest.mark.parametrize("tallies", [[], CUSTOM_TALLIES], ids=["paper-tallies", "custom-tallies"])
def test_both_loops_give_the_same_numbers_for_any_agent_model(tmp_path, tallies):
    """A heterogeneous team, a non-integer vector, a learning opponent with personalities (mixed too),
    paper and custom tallies: one batch, the fused loop and the TorchRL loop, bit for bit."""
    outs = {}
    for loop in ("fused", "torchrl"):
        cfg = typed("experiment.name=models", f"out_dir={tmp_path / loop}", f"training.loop={loop}", *tallies)
        cfg.experiment.cases = [type(cfg.single_case())(**c) for c in CASES]
        run(cfg)
        outs[loop] = results(tmp_path / loop)
    assert_same(outs["fused"], outs["torchrl"])
    names = sorted({k.split("/")[0] for k in outs["fused"]})
    assert names == sorted([
        "static-C_FN.TSx4-D_TN-G_none", "static-C_none-D_none-G_A0.25_1.5_0_2.75",
        "learning-C_none-D_none-G_none-vs-C_TS-D_none-G_FN.nonex3.FS",
    ])  # fmt: skip
    info = json.loads(next((tmp_path / "fused").rglob("learning-*/case.json")).read_text())
    team1 = info["teams"][1]["agents"]
    assert [r["personality"] for r in team1["gunner"]] == ["FN", "none", "none", "none", "FS"]
    assert [r["A"] for r in team1["commander"]] == [[1.0, 0.0, 1.0, 0.0]] * 5
    assert info["tallies_name"] == ("custom" if tallies else "paper")
    if tallies:
        assert info["tallies"]["commander"][0] == [0.0, 0.0, 0.0, 2.0]


def test_the_models_change_the_learning(tmp_path):
    """Each part of the model reaches the learner: the opponent's personality changes team 1's tables, and
    custom tallies change team 0's (same battles otherwise)."""

    def tables(*overrides):
        folder = tmp_path / str(len(list(tmp_path.iterdir())))
        run(typed(f"out_dir={folder}", "experiment.rounds=6", "experiment.epoch_rounds=3", "arena.max_round_turns=120",
                  *overrides))  # fmt: skip
        return torch.load(next(folder.rglob("qtables.pt")))

    plain = tables("opponent=learning", "commander=FN")
    vs = tables("opponent=learning", "commander=FN", "opponent.commander=TS")
    assert not torch.equal(plain["commander"][:, 1], vs["commander"][:, 1])
    custom = tables("opponent=learning", "commander=FN", *CUSTOM_TALLIES)
    assert not torch.equal(plain["commander"][:, 0], custom["commander"][:, 0])


def test_a_users_personality_file(tmp_path):
    """``conf/personality/<name>.yaml`` is all a user adds: ``commander=<name>`` and per-robot lists find it."""
    conf = tmp_path / "conf"
    shutil.copytree(CONF, conf)
    (conf / "personality" / "bold.yaml").write_text("name: bold\nA: [0, 0.5, 2, 0]\n")
    cfg = validate(typed("commander=bold", "driver.robots=[bold,TS,TS,TS,TS]", conf=conf))
    assert cfg.commander.name == "bold" and cfg.commander.A == [0, 0.5, 2, 0]
    assert cfg.single_case().name == "static-C_bold-D_bold.TSx4-G_none"
    register_configs(CONF)  # the project's catalog again for the other tests in this process


BAD = [
    (["commander.robots=[FN,XX,TS,TS,TS]"], "commander.robots[1] must be a personality (none, TS, TN, FS, FN)"),
    (["commander.A=[0,1,0]"], "commander.A must be a vector of 4 numbers (A_S, A_N, A_T, A_F), got [0, 1, 0]"),
    (["commander.A=[0,-1,0,1]"], "commander.A must have entries >= 0 (A_S, A_N, A_T, A_F), got [0, -1, 0, 1]"),
    (["driver.robots=[FN,TS]"], "driver.robots must list one personality per robot of the team (5), got 2"),
    (["opponent=learning", "opponent.gunner=[FN,TS,TS]"], "opponent.gunner must list one personality per robot"),
    (["tallies.driver=[[1,0,0,1]]"], "tallies.driver must be 5 rows (one per action) of 4 numbers [S, N, T, F]"),
    (
        ["opponent.commander=TS"],
        "opponent.commander=TS: the static opponent (MyFirstTeam) is scripted and has no agents",
    ),
    (["experiment=paper", "commander.A=[0,1,0,0]"], "commander=A0_1_0_0 has no effect with experiment=paper"),
]


@pytest.mark.parametrize(("overrides", "message"), BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_models_are_config_errors(overrides, message):
    with pytest.raises(ConfigError) as info:
        validate(typed(*overrides))
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_bad_experiment_cases():
    cfg = typed("experiment.name=x")
    cfg.experiment.cases = [type(cfg.single_case())("static", opponent_driver="FN")]
    with pytest.raises(ConfigError, match=r"^experiment.cases\[0\].opponent_driver=FN: the static opponent"):
        validate(cfg)
    cfg.experiment.cases = [type(cfg.single_case())("learning", commander=["FN"] * 4)]
    with pytest.raises(ConfigError, match=r"^experiment.cases\[0\].commander must list one personality per robot"):
        validate(cfg)


COMMANDS = [
    ["commander.robots=[FN,TS,TS,TS,TS]", "driver=TN"],
    ["commander.A=[0,1.5,0,1]"],
    ["opponent=learning", "opponent.commander=TS"],
]
EXPECTED = {  # what each command's name says, robot by robot: (team, role) -> the robots' A
    0: {(0, "commander"): [[0, 1, 0, 1]] + [[1, 0, 1, 0]] * 4, (0, "driver"): [[0, 1, 1, 0]] * 5},
    1: {(0, "commander"): [[0, 1.5, 0, 1]] * 5},
    2: {(1, "commander"): [[1, 0, 1, 0]] * 5, (0, "commander"): [[0, 0, 0, 0]] * 5},
}


@pytest.fixture(scope="module")
def command_runs(tmp_path_factory) -> dict:
    """The issue's three command lines with both loops, forked from one interpreter (tests/cli_runs.py)."""
    root = tmp_path_factory.mktemp("models")
    argvs, where = [], {}
    for k, args in enumerate(COMMANDS):
        for loop in ("fused", "torchrl"):
            where[k, loop] = root / f"{k}-{loop}"
            argvs.append(["debug=fast", f"training.loop={loop}", f"hydra.run.dir={where[k, loop]}",
                          "logger.battle_clip=false", *args])  # fmt: skip
    runs = run_many("scripts/train.py", argvs, preload=("hydra", "paltorch.cli", "paltorch.config_store",
                                                        "paltorch.training"))  # fmt: skip
    return {key: (out, where[key]) for key, out in zip(where, runs, strict=True)}


@pytest.mark.slow
@pytest.mark.parametrize("k", range(len(COMMANDS)), ids=[" ".join(c) for c in COMMANDS])
def test_the_documented_command_lines(command_runs, k):
    (fused, a), (torchrl, b) = command_runs[k, "fused"], command_runs[k, "torchrl"]
    assert fused.returncode == 0 and torchrl.returncode == 0, fused.stderr[-2000:] + torchrl.stderr[-2000:]
    assert_same(results(a), results(b))
    info = json.loads((a / "case.json").read_text())
    for team in (0, 1):
        for role in ("commander", "driver", "gunner"):
            robots = info["teams"][team]["agents"]
            want = EXPECTED[k].get((team, role))
            if robots is None:  # the static opponent: scripted, no agents
                assert (
                    team == 1 and info["opponent"] == "static" and info["teams"][1]["program"].endswith("MyFirstTeam")
                )
                continue
            assert len(robots[role]) == 5 and all("personality" in r for r in robots[role])
            assert [r["A"] for r in robots[role]] == (want if want is not None else [[0.0] * 4] * 5)
    assert info["name"] in fused.stdout


@pytest.mark.slow
def test_the_hparams_row_carries_the_composition(command_runs):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    from tensorboard.plugins.hparams import plugin_data_pb2

    out, folder = command_runs[0, "fused"]
    acc = EventAccumulator(str(folder))
    acc.Reload()
    data = plugin_data_pb2.HParamsPluginData.FromString(
        acc.PluginTagToContent("hparams")["_hparams_/session_start_info"]
    )
    hp = {k: v.string_value for k, v in data.session_start_info.hparams.items()}
    assert hp["commander"] == "FN.TSx4" and hp["commander[0]"] == "FN" and hp["commander[4]"] == "TS"
    assert hp["driver"] == "TN" and hp["opponent.commander"] == "none" and hp["tallies"] == "paper"
