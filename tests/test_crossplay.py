"""``experiment=crossplay``: every ordered pair of teams in one batch, both learning; the matrix files."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from paltorch.config import ConfigError, TrainConfig
from paltorch.training import run

TEAMS = [{"name": "plain"}, {"name": "FN", "commander": "FN"}, {"commander": ["FN", "TS", "TS", "TS", "TS"]}]


def crossplay(out: Path, teams=TEAMS) -> TrainConfig:
    return TrainConfig.from_dict({
        "experiment": {"name": "crossplay", "replications": 2, "rounds": 4, "epoch_rounds": 2, "teams": teams},
        "arena": {"max_round_turns": 60}, "out_dir": str(out),
        "logger": {"progress": False, "qtable_images": False, "battle_clip": False},
    })  # fmt: skip


def test_a_crossplay_plays_every_ordered_pair_and_writes_the_matrix(tmp_path):
    cfg = crossplay(tmp_path)
    cases = cfg.cases()
    assert len(cases) == 6 and all(c.opponent == "learning" for c in cases)
    assert (cases[0].commander, cases[0].opponent_commander) == ("none", "FN")
    result = run(cfg)
    assert result.turns > 0
    with open(tmp_path / "crossplay.csv") as f:
        matrix = list(csv.DictReader(f))
    names = ["plain", "FN", "C_FN.TSx4-D_none-G_none"]
    assert [(r["team"], r["opponent"]) for r in matrix] == [(a, b) for a in names for b in names if a != b]
    # the pooled ED difference of (a, b) is the mean over the battles of both cases, from a's side
    ed = {c.name: (np.array(c.battle_ed), np.array(c.battle_opponent_ed)) for c in result.cases}
    ab, ba = ed[cases[0].name], ed[cases[2].name]  # plain vs FN, FN vs plain
    expected = np.concatenate([ab[0] - ab[1], ba[1] - ba[0]]).mean()
    assert float(matrix[0]["ed_difference"]) == pytest.approx(expected, rel=1e-5)
    with open(tmp_path / "ranking.csv") as f:
        assert sorted(r["team"] for r in csv.DictReader(f)) == sorted(names)
    assert (tmp_path / "crossplay.png").stat().st_size > 10_000
    assert "| plain |" in (tmp_path / "crossplay.md").read_text()


@pytest.mark.parametrize(
    ("teams", "message"),
    [
        ([{"commander": "FN"}], "experiment.teams must list at least 2 teams for a crossplay, got 1"),
        ([{"commander": "FN"}, {"commander": "XX"}], "experiment.teams[1].commander must be a personality"),
        ([{"commander": "FN"}, {"commander": [0, 1, 0, 1]}], "same composition as experiment.teams[0]"),
        ([{"name": "a"}, {"name": "a", "commander": "TS"}], "repeats the team name 'a'"),
    ],
)
def test_bad_crossplays_are_one_line_errors(tmp_path, teams, message):
    with pytest.raises(ConfigError) as info:
        run(crossplay(tmp_path / "bad", teams))
    assert message in str(info.value) and "\n" not in str(info.value)
    assert not (tmp_path / "bad").exists()
