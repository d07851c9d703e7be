"""``paltorch.tune.space``: keys, domains, one-line errors, and trials as config values and overrides."""

from __future__ import annotations

import optuna
import pytest

from paltorch.config import ConfigError, TrainConfig
from paltorch.tune.space import assemble, flatten, overrides_of, parse_space

BASE = TrainConfig()


def test_flatten_takes_nested_and_dotted_keys_and_keeps_ranges():
    space = {"tactics": {"fire_power": {"low": 1, "high": 3}}, "commander": {"robots": ["FN", "TS"]}, "driver": ["TS"]}
    assert flatten(space) == {"tactics.fire_power": {"low": 1, "high": 3}, "commander.robots": ["FN", "TS"],
                              "driver": ["TS"]}  # fmt: skip


def test_parameters_of_each_kind_of_key():
    learning = TrainConfig.from_dict({"opponent": {"name": "learning"}})
    params = parse_space({"commander": {"robots": ["FN", "TS"]}, "driver": {"A": {"low": 0, "high": 2}},
                          "gunner": ["none", "FN"], "opponent": {"commander": ["TS", "FN"]},
                          "tactics": {"gunner_max_turns": {"low": 20, "high": 60, "step": 20}},
                          "learner": {"epsilon": {"low": 0.01, "high": 0.3, "log": True}}}, learning)  # fmt: skip
    names = [p.name for p in params]
    assert names[:5] == [f"commander.robots[{k}]" for k in range(5)]
    assert names[5:9] == [f"driver.A[{i}]" for i in range(4)]
    assert names[9:] == ["gunner", "opponent.commander", "tactics.gunner_max_turns", "learner.epsilon"]
    by = {p.name: p for p in params}
    assert by["tactics.gunner_max_turns"].integer and not by["learner.epsilon"].integer
    assert by["opponent.commander"].team == 1 and by["tactics.gunner_max_turns"].team is None


def test_a_trial_becomes_specs_globals_and_train_overrides():
    params = parse_space({"commander": {"robots": ["FN", "TS"]}, "driver": {"A": {"low": 0, "high": 2}},
                          "gunner": ["FN"], "tactics": {"fire_power": [1.5, 3.0]}}, BASE)  # fmt: skip
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    trial = study.ask()
    values = {p.name: p.suggest(trial) for p in params}
    specs, globals_ = assemble(params, values)
    assert set(specs) == {(0, "commander"), (0, "driver"), (0, "gunner")}
    assert len(specs[0, "commander"]) == 5 and all(x in ("FN", "TS") for x in specs[0, "commander"])
    assert len(specs[0, "driver"]) == 4 and all(0 <= x <= 2 for x in specs[0, "driver"])
    assert specs[0, "gunner"] == "FN" and globals_["tactics.fire_power"] in (1.5, 3.0)
    line = overrides_of(params, values)
    assert line[0] == "commander.robots=[" + ",".join(specs[0, "commander"]) + "]"
    assert line[1].startswith("driver.A=[") and line[2] == "gunner=FN" and line[3].startswith("tactics.fire_power=")


@pytest.mark.parametrize(
    ("space", "message"),
    [
        ({}, "tune.space is empty"),
        ({"tactics": {"fire_pwr": [1, 2]}}, "unknown key 'tactics.fire_pwr'; allowed: commander"),
        ({"arena": {"width": [800]}}, "unknown key 'arena.width'"),
        ({"commander": ["FN", "XX"]}, "tune.space.commander: 'XX' is not a personality; allowed: none, TS"),
        ({"commander": []}, "tune.space.commander must be a non-empty list"),
        ({"commander": ["FN"], "commander.robots": ["TS"]}, "commander already searches this role"),
        ({"commander": {"A": ["FN"]}}, "tune.space.commander.A must be a range"),
        ({"commander": {"A": {"low": -1, "high": 2}}}, "commander.A.low must be >= 0"),
        ({"tactics": {"fire_power": {"low": 0.5, "high": 5}}}, "tactics.fire_power must be in [0.1, 3.0]"),
        ({"tactics": {"gunner_max_turns": {"low": 1.5, "high": 5}}}, "is an integer key"),
        ({"learner": {"alpha": {"low": 0.5, "high": 0.1}}}, "low (0.5) must be <= high (0.1)"),
        ({"learner": {"reward_adjustment": ["scale", "nope"]}}, "'nope' is not one of"),
        ({"opponent": {"commander": ["FN"]}}, "the static opponent (MyFirstTeam) has no agents"),
    ],
)
def test_bad_spaces_are_one_line_errors_naming_the_key(space, message):
    with pytest.raises(ConfigError) as info:
        parse_space(space, BASE)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_personality_search_needs_a_single_case_base():
    study2 = TrainConfig.from_dict(
        {"experiment": {"name": "study2", "cases": [{"opponent": "learning", "commander": "TS"}]}}
    )
    with pytest.raises(ConfigError, match="starts from one case"):
        parse_space({"commander": ["FN"]}, study2)
    assert parse_space({"tactics": {"fire_power": [2.0, 3.0]}}, study2)[0].key == "tactics.fire_power"


def test_the_best_line_keeps_the_base_overrides_a_trial_does_not_set():
    from types import SimpleNamespace

    from paltorch.tune.results import _base_line

    params = parse_space({"commander": ["FN"], "tactics": {"fire_power": [1.0, 2.0]}}, BASE)
    base = ["debug=fast", "tactics.aim_tolerance_deg=6", "tactics.fire_power=3", "commander=TS", "commander.A=[0,1,0,1]",
            "driver=TN", "tune.trials=4", "resume=true", "hydra.run.dir=x", "seed=3"]  # fmt: skip
    kept = _base_line(SimpleNamespace(params=params, base_overrides=base))
    assert kept == ["debug=fast", "tactics.aim_tolerance_deg=6", "driver=TN", "seed=3"]
