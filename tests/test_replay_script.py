"""``scripts/replay.py`` on a real debug run (subprocess), the ``battle/replay`` clip that training
logs, and one-line errors for bad input."""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from scripts.replay import main

ROOT = Path(__file__).resolve().parents[1]


def sh(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def debug_run(tmp_path_factory) -> Path:
    """``scripts/train.py debug=fast`` (2 replications x 4 rounds of at most 60 turns)."""
    run_dir = tmp_path_factory.mktemp("debug_run") / "run"
    out = sh("scripts/train.py", "debug=fast", f"hydra.run.dir={run_dir}")
    assert out.returncode == 0, out.stderr[-3000:]
    return run_dir


@pytest.mark.slow
def test_training_logs_the_battle_clip(debug_run):
    acc = EventAccumulator(str(debug_run), size_guidance={"images": 0})
    acc.Reload()
    assert "battle/replay" in acc.Tags()["images"]
    (event,) = acc.Images("battle/replay")
    assert event.step == 4 and (event.width, event.height) == (320, 240)
    gif = Image.open(io.BytesIO(event.encoded_image_string))
    assert gif.format == "GIF" and gif.n_frames > 5  # every 2nd turn of a round of up to 60 turns


@pytest.mark.slow
def test_replay_writes_a_gif(debug_run, tmp_path):
    out = tmp_path / "round.gif"
    run = sh("scripts/replay.py", str(debug_run), "--replication", "1", "--out", str(out), "--max-turns", "30",
             "--every", "3", "--size", "200", "--epsilon", "0.1")  # fmt: skip
    assert run.returncode == 0, run.stderr[-3000:]
    assert str(out) in run.stdout and "replication 1" in run.stdout
    gif = Image.open(out)
    assert gif.format == "GIF" and gif.size == (200, 150) and gif.n_frames >= 5


@pytest.mark.slow
def test_replay_default_output_is_in_the_case_folder(debug_run, capsys):
    assert main([str(debug_run), "--max-turns", "6", "--size", "100"]) == 0
    assert Image.open(debug_run / "replay.gif").n_frames == 7  # the start and 6 turns
    assert "7 frames" in capsys.readouterr().out


@pytest.fixture
def experiment_run(debug_run, tmp_path) -> Path:
    """An experiment-shaped folder: two case folders (copies of the debug case)."""
    root = tmp_path / "experiment"
    for name in ("static-C_none-D_none-G_none", "static-C_FN-D_none-G_none"):
        case = root / name
        case.mkdir(parents=True)
        shutil.copy(debug_run / "qtables.pt", case)
        text = (debug_run / "case.json").read_text().replace("static-C_none-D_none-G_none", name)
        (case / "case.json").write_text(
            text.replace('"commander": "none"', '"commander": "FN"') if "FN" in name else text
        )
    return root


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["{tmp}"], "error: RUN_DIR '{tmp}' is not a finished paltorch run folder"),
        (["{run}", "--case", "nope"], "error: --case 'nope' is not a case of RUN_DIR; choose one of ['static-C_none"),
        (["{run}", "--replication", "2"], "error: --replication must be an integer in [0, 1] (the case has 2"),
        (["{run}", "--replication", "x"], "error: argument --replication: invalid int value: 'x'"),
        (["{run}", "--epsilon", "1.5"], "error: --epsilon must be a number in [0, 1], got 1.5"),
        (["{run}", "--max-turns", "0"], "error: --max-turns must be an integer >= 1, got 0"),
        (["{run}", "--out", "{tmp}/missing/x.gif"], "error: --out '{tmp}/missing/x.gif': the folder"),
        (["{exp}"], "error: --case is required: RUN_DIR holds 2 cases; choose one of ['static-C_FN-D_none-G_none'"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message, debug_run, experiment_run, tmp_path, capsys):
    fill = {"run": str(debug_run), "exp": str(experiment_run), "tmp": str(tmp_path)}
    assert main([a.format(**fill) for a in args]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message.format(**fill)) and err.count("\n") == 1, err


@pytest.mark.slow
def test_experiment_case_and_subprocess_exit_status(experiment_run, tmp_path):
    assert main([str(experiment_run), "--case", "static-C_FN-D_none-G_none", "--max-turns", "2", "--size", "80"]) == 0
    assert (experiment_run / "static-C_FN-D_none-G_none" / "replay.gif").is_file()
    run = sh("scripts/replay.py", str(tmp_path / "nothing"))
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "Traceback" not in run.stderr


def test_a_png_name_saves_the_last_frame(debug_run, tmp_path):
    out = tmp_path / "frame.png"
    assert main([str(debug_run), "--max-turns", "3", "--size", "100", "--out", str(out)]) == 0
    png = Image.open(out)
    assert png.format == "PNG" and png.size == (100, 75)
