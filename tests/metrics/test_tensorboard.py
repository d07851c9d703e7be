"""CaseWriter: the tags and values TensorBoard reads back from the event files (real TensorBoard)."""

from __future__ import annotations

import math

import pytest
import torch
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
from tensorboard.plugins.custom_scalar import layout_pb2

from paltorch.metrics.tensorboard import CaseWriter
from paltorch.pal.personality import ACTION_NAMES, ROLES

REPS, ROUNDS, EPOCH = 3, 4, 2


def read(path) -> EventAccumulator:
    acc = EventAccumulator(str(path), size_guidance={"scalars": 0, "images": 0, "tensors": 0})
    acc.Reload()
    return acc


def values(acc: EventAccumulator, tag: str) -> list[tuple[int, float]]:
    return [(e.step, e.value) for e in acc.Scalars(tag)]


@pytest.fixture
def data():
    g = torch.Generator().manual_seed(0)
    team_ed = torch.rand(REPS, ROUNDS, 2, generator=g, dtype=torch.float64) - 0.5  # [reps, rounds, T]
    decided = torch.randint(10, 100, (REPS, ROUNDS), generator=g)
    winner = torch.randint(0, 3, (REPS, ROUNDS), generator=g)
    actions = {role: torch.randint(0, 5, (REPS, ROUNDS, 2, len(ACTION_NAMES[role])), generator=g) for role in ROLES}
    return team_ed, decided, winner, actions


def test_curves_margins_and_actions(tmp_path, data):
    team_ed, decided, winner, actions = data
    w = CaseWriter(tmp_path, EPOCH)
    w.log_rounds(team_ed, decided, winner, actions, done=1)
    w.log_rounds(team_ed, decided, winner, actions, done=1)  # nothing new
    w.log_rounds(team_ed, decided, winner, actions, done=ROUNDS)
    w.close()
    acc = read(tmp_path)
    team = values(acc, "ed/team")
    assert [s for s, _ in team] == [1, 2, 3, 4]
    for (_, v), k in zip(team, range(ROUNDS), strict=True):
        assert v == pytest.approx(float(team_ed[:, k, 0].mean()))
    assert values(acc, "ed/opponent")[2][1] == pytest.approx(float(team_ed[:, 2, 1].mean()))
    per_rep = team_ed[:, 2:4, 0].mean(1)  # the second epoch
    m, se = float(per_rep.mean()), float(per_rep.std()) / math.sqrt(REPS)
    assert [s for s, _ in values(acc, "ed/epoch/mean")] == [2, 4]
    assert values(acc, "ed/epoch/mean")[1][1] == pytest.approx(m)
    assert values(acc, "ed/epoch/lower")[1][1] == pytest.approx(m - se)
    assert values(acc, "ed/epoch/upper")[1][1] == pytest.approx(m + se)
    share = actions["gunner"][:, 0:2, 0].sum((0, 1)).double()
    share = share / share.sum()
    assert values(acc, f"actions/gunner/{ACTION_NAMES['gunner'][3]}")[0][1] == pytest.approx(float(share[3]))
    assert values(acc, "rounds/win_rate")[0][1] == pytest.approx(float((winner[:, 0:2] == 1).double().mean()))
    # the margin charts of the Custom Scalars tab
    assert "custom_scalars__config__" in acc.PluginTagToContent("custom_scalars")
    layout = layout_pb2.Layout()
    layout.ParseFromString(acc.Tensors("custom_scalars__config__")[0].tensor_proto.string_val[0])
    margins = {c.title: c.margin.series[0] for cat in layout.category for c in cat.chart if c.HasField("margin")}
    series = margins["PAL team ED per epoch (mean ± s.e.)"]
    assert (series.value, series.lower, series.upper) == ("ed/epoch/mean", "ed/epoch/lower", "ed/epoch/upper")
    assert "opponent ED per epoch (mean ± s.e.)" in margins


def test_resume_purges_what_came_after_the_checkpoint(tmp_path, data):
    team_ed, decided, winner, actions = data
    w = CaseWriter(tmp_path, EPOCH)
    w.log_rounds(team_ed, decided, winner, actions, done=3)  # rounds 1-3 logged, then "crash"
    w.close()
    w = CaseWriter(tmp_path, EPOCH, logged_rounds=2)  # the checkpoint had 2 rounds logged
    w.log_rounds(team_ed, decided, winner, actions, done=ROUNDS)
    w.close()
    steps = [s for s, _ in values(read(tmp_path), "ed/team")]
    assert steps == [1, 2, 3, 4]


def test_qtable_images_and_hparams(tmp_path):
    tables = {role: torch.randn(2, 2, 5, 72, len(ACTION_NAMES[role]), dtype=torch.float64) for role in ROLES}
    w = CaseWriter(tmp_path, EPOCH)
    w.log_qtables(tables, step=4)
    w.log_hparams({"commander": "FN", "driver": "none", "gunner": "none", "opponent": "static", "alpha": 0.1},
                  {"hparam/last_epoch_ed": -0.2})  # fmt: skip
    w.close()
    acc = read(tmp_path)
    assert sorted(acc.Tags()["images"]) == [f"qtable/{role}" for role in sorted(ROLES)]
    assert acc.Images("qtable/gunner")[0].height > 100
    assert "_hparams_/session_start_info" in acc.PluginTagToContent("hparams")
    assert values(acc, "hparam/last_epoch_ed")[0][1] == pytest.approx(-0.2)
