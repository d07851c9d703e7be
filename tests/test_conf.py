"""Every config composes, with the paper's defaults, and the presets hold what they say (real Hydra)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import OmegaConf

from paltorch.cli import check_overrides, group_options
from paltorch.config import PAPER_CASES, CaseSettings, TrainConfig, validate
from paltorch.config_store import register_configs
from paltorch.pal.personality import PERSONALITIES, ROLES

CONF = Path(__file__).resolve().parents[1] / "conf"
register_configs()


def load(*overrides: str, hydra_config: bool = False):
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose("config", overrides=["out_dir=unused", *overrides], return_hydra_config=hydra_config)


def typed(*overrides: str) -> TrainConfig:
    cfg = OmegaConf.to_object(load(*overrides))
    assert isinstance(cfg, TrainConfig)
    return validate(cfg)


def test_defaults_reproduce_the_paper():
    cfg = typed()
    e = cfg.experiment
    assert (e.replications, e.rounds, e.epoch_rounds) == (25, 1500, 55)
    assert [getattr(cfg, r).name for r in ROLES] == ["none"] * 3 and cfg.opponent.name == "static"
    assert (cfg.learner.alpha, cfg.learner.gamma, cfg.learner.epsilon) == (0.1, 0.9, 0.1)
    assert (cfg.arena.width, cfg.arena.height, cfg.arena.robots_per_team) == (800, 600, 5)
    assert cfg.cases()[0].name == "static-C_none-D_none-G_none"


@pytest.mark.parametrize("group", ["arena", "commander", "driver", "gunner", "opponent", "learner", "tactics",
                                   "experiment", "logger", "case", "debug"])  # fmt: skip
def test_every_option_of_every_group_composes(group):
    for option in group_options(CONF, group):
        typed(f"{group}={option}")


@pytest.mark.parametrize("role", ROLES)
@pytest.mark.parametrize("name", list(PERSONALITIES))
def test_role_groups(role, name):
    assert getattr(typed(f"{role}={name}"), role).name == name


def test_cases_and_the_cli_wins():
    cfg = typed("case=driver_TS", "opponent=learning")
    assert cfg.cases()[0].name == "learning-C_none-D_TS-G_none"
    assert typed("case=commander_FN", "commander=TS").commander.name == "TS"
    assert len(group_options(CONF, "case")) == 12


def test_run_name_and_folders():
    cfg = load("commander=FN", "opponent=learning", "seed=3")
    assert cfg.run_name == "learning-C_FN-D_none-G_none"
    h = load("commander=FN", hydra_config=True).hydra
    assert h.run.dir == "outputs/static-C_FN-D_none-G_none/seed0"
    assert load("debug=fast", hydra_config=True).hydra.run.dir.startswith("outputs/debug/")


def test_paper24_sweep():
    h = load("+sweep=paper24", hydra_config=True).hydra
    assert h.sweeper.params == {"opponent": "static,learning", "case": "glob(*)"}
    assert h.sweep.dir == "multirun/paper24/seed0" and h.sweep.subdir == "static-C_none-D_none-G_none"


def test_experiment_paper_is_table6_in_order():
    cfg = typed("experiment=paper")
    cases = cfg.cases()
    assert len(cases) == 24 and cfg.run_name == "paper"
    assert [c.table6_case for c in cases] == list(range(1, 25))
    assert cases[3] == CaseSettings("static", "FN") and cases[20] == CaseSettings("learning", driver="TS")
    assert sorted(PAPER_CASES.values()) == list(range(1, 25))


@pytest.mark.parametrize(("name", "count", "opponents"), [("study1", 12, {"static"}), ("study2", 12, {"learning"})])
def test_studies(name, count, opponents):
    cases = typed(f"experiment={name}").cases()
    assert len(cases) == count and {c.opponent for c in cases} == opponents
    assert len({c.name for c in cases}) == count


def test_future_work():
    cases = typed("experiment=future_work", "opponent=learning").cases()
    assert len(cases) == 16 and {c.commander for c in cases} == {"FN"} and {c.opponent for c in cases} == {"learning"}
    assert {(c.driver, c.gunner) for c in cases} == {
        (d, g) for d in "TS TN FS FN".split() for g in "TS TN FS FN".split()
    }
    h = load("+sweep=future_work", hydra_config=True).hydra
    assert h.sweeper.params == {"driver": "TS,TN,FS,FN", "gunner": "TS,TN,FS,FN"}


def test_schema_rejects_wrong_types_and_keys():
    with pytest.raises(Exception, match="experiment.rounds"):
        load("experiment.rounds=abc")
    with pytest.raises(Exception, match="nope"):
        load("learner.nope=1")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["commander=XX"], "commander=XX: allowed values are FN, FS, TN, TS, none"),
        (["-m", "driver=TS,YY"], "driver=YY: allowed values"),
        (["opponent=sample"], "opponent=sample: allowed values are learning, static"),
        (["rounds=0"], "rounds is not a config key; did you mean experiment.rounds?"),
    ],
)
def test_command_line_checks(argv, message):
    assert message in check_overrides(argv, CONF)


def test_command_line_checks_pass_good_input():
    assert (
        check_overrides(["-m", "commander=FN,TS", "case=glob(*)", "+sweep=paper24", "hydra.run.dir=x", "seed=1"], CONF)
        is None
    )


def test_the_learner_group_offers_tabular_dqn_and_ppo():
    """``learner=tabular`` is ``learner=default``; the neural learners validate with their own keys only, and
    name their run folders after themselves."""
    from paltorch.config import LEARNER_KEYS, validate
    from tests.test_agent_models import typed

    assert typed("learner=tabular").learner == typed("learner=default").learner
    for name in ("dqn", "ppo"):
        cfg = validate(typed(f"learner={name}"))
        own = cfg.learner.own_keys()
        assert set(own) == {"name", "gamma", "reward_adjustment", *LEARNER_KEYS[name]}
        assert all(v is not None for v in own.values())
        assert cfg.run_name.endswith(f"-{name}")
    assert typed("learner=dqn", "env.observation=features").run_name.endswith("-dqn-features")
