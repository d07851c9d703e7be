"""Safe files: a run folder holds data only, and opening one made by someone else runs no code.

A checkpoint is tensors and scalars by path (``paltorch.state``), read with ``weights_only=True``;
a pickle (the format before 2, or a hostile file) is refused unopened with one line; a truncated
or tampered checkpoint stops with one line naming the file (real runs, real ``torch.save`` files)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import torch

from paltorch.config import ConfigError
from paltorch.outputs import CHECKPOINT_FILE, CHECKPOINT_FORMAT, load_checkpoint
from paltorch.training import run
from tests.test_training_run import config

MARKER = "paltorch_pickle_ran"


class _Payload:
    """Unpickling this runs code: it creates the marker file."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __reduce__(self):
        return (os.makedirs, (self.path,))


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("safe") / "run"
    run(config(folder, opponent={"name": "learning"}, commander={"name": "FN"}))
    return folder


def test_every_file_of_a_run_loads_as_plain_data(finished):
    state = torch.load(finished / CHECKPOINT_FILE, weights_only=True)
    assert state["format"] == CHECKPOINT_FORMAT and state["tensors"]["recorder/done_rounds"].min() == 6
    assert all(isinstance(v, torch.Tensor) for v in state["tensors"].values())
    assert all(isinstance(v, (bool, int, float, str, type(None))) for v in state["values"].values())
    tables = torch.load(finished / "qtables.pt", weights_only=True)
    assert set(tables) == {"commander", "driver", "gunner"}
    with np.load(finished / "metrics.npz", allow_pickle=False) as m:
        assert m["team_ed"].shape == (12, 2)


def _resume(folder: Path):
    return run(config(folder, opponent={"name": "learning"}, commander={"name": "FN"}, resume=True))


def test_a_pickle_that_would_run_code_is_not_opened(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    (folder / "run.json").write_text('{"status": "interrupted"}')
    marker = tmp_path / MARKER
    torch.save({"format": 1, "env": _Payload(str(marker))}, folder / CHECKPOINT_FILE)
    with pytest.raises(ConfigError) as info:
        _resume(folder)
    message = str(info.value)
    assert "\n" not in message and str(folder / CHECKPOINT_FILE) in message and "is a pickle" in message
    assert not marker.exists(), "unpickling ran code"


@pytest.mark.parametrize("damage", ["truncated", "tampered", "other format"])
def test_a_damaged_checkpoint_stops_with_one_line_naming_it(finished, tmp_path, damage):
    import shutil

    folder = tmp_path / "run"
    shutil.copytree(finished, folder)
    (folder / "run.json").write_text('{"status": "interrupted"}')
    path = folder / CHECKPOINT_FILE
    if damage == "truncated":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    else:
        state = load_checkpoint(folder)
        if damage == "tampered":
            state["tensors"]["recorder/done_rounds"] = torch.zeros(5, dtype=torch.int64)  # the wrong shape
        else:
            state["format"] = 99
        torch.save(state, path)
    with pytest.raises(ConfigError) as info:
        _resume(folder)
    message = str(info.value)
    assert "\n" not in message and str(path) in message
    assert {"truncated": "damaged or truncated", "tampered": "does not fit this run",
            "other format": "has checkpoint format 99"}[damage] in message  # fmt: skip
