"""The files of a run folder, each written atomically (DESIGN §6-7).

A run folder holds ``run.json`` (status: running, interrupted, failed or finished), ``checkpoint.pt``
(everything needed to continue) and, once finished, one case folder per case (the run folder itself
for a single case) with ``case.json``, ``metrics.npz``, ``qtables.pt`` and TensorBoard event files.
Results appear only when a case is complete: a failed or interrupted run leaves no half-written
results, only its last valid checkpoint.
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

RUN_FILE = "run.json"
CHECKPOINT_FILE = "checkpoint.pt"
CASE_FILE = "case.json"
METRICS_FILE = "metrics.npz"
QTABLES_FILE = "qtables.pt"
CHECKPOINT_FORMAT = 1


def atomic_write(path: Path, write: Callable[[io.BufferedWriter], None]) -> None:
    """Writes through a temporary file in the same folder, then renames it over ``path``."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def write_json(path: Path, data: dict) -> None:
    atomic_write(path, lambda f: f.write((json.dumps(data, indent=2) + "\n").encode()))


def read_status(run_dir: Path) -> dict | None:
    """``run.json`` of ``run_dir``, or None if it is not a run folder."""
    path = Path(run_dir) / RUN_FILE
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def save_checkpoint(run_dir: Path, state: dict) -> None:
    """Pickles ``state`` (env, policy, learner, recorder, loop state) with ``torch.save``."""
    atomic_write(Path(run_dir) / CHECKPOINT_FILE, lambda f: torch.save({"format": CHECKPOINT_FORMAT, **state}, f))


def load_checkpoint(run_dir: Path) -> dict:
    """The state saved by ``save_checkpoint``. Only load checkpoints you wrote: they are pickles."""
    state = torch.load(Path(run_dir) / CHECKPOINT_FILE, weights_only=False)
    if state.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"checkpoint format {state.get('format')!r} is not {CHECKPOINT_FORMAT}")
    return state


def write_case(case_dir: Path, info: dict, rows: dict[str, np.ndarray], qtables: dict[str, torch.Tensor]) -> None:
    """The result files of one case; ``case.json`` last, so its presence means the case is complete."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    atomic_write(case_dir / METRICS_FILE, lambda f: np.savez_compressed(f, **rows))
    atomic_write(case_dir / QTABLES_FILE, lambda f: torch.save({k: v.clone() for k, v in qtables.items()}, f))
    write_json(case_dir / CASE_FILE, info)
