"""The files of a run folder, each written atomically (DESIGN §6-7).

A run folder holds ``run.json`` (status: running, interrupted, failed or finished), ``checkpoint.pt``
(everything needed to continue) and, once finished, one case folder per case (the run folder itself
for a single case) with ``case.json``, ``metrics.npz``, ``qtables.pt`` and TensorBoard event files.
Every file is data only: JSON, npz, or ``torch.save`` of tensors, lists, dicts and scalars, read with
``torch.load(..., weights_only=True)``, so opening a run folder made by someone else runs no code.
Results appear only when a case is complete: a failed or interrupted run leaves no half-written
results, only its last valid checkpoint.
"""

from __future__ import annotations

import io
import json
import os
import pickle
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

RUN_FILE = "run.json"
CHECKPOINT_FILE = "checkpoint.pt"
CASE_FILE = "case.json"
METRICS_FILE = "metrics.npz"
QTABLES_FILE = "qtables.pt"
NETWORKS_FILE = "networks.pt"  # a neural learner's: role/parameter -> [networks of the case, ...] (paltorch.pal.dqn)
CHECKPOINT_FORMAT = 2  # 2: tensors and scalars by path (paltorch.state); 1 was a pickle of the run's objects


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: damaged, truncated, of another format, or a pickle."""


def atomic_write(path: Path, write: Callable[[io.BufferedWriter], None]) -> None:
    """Writes through a temporary file in the same folder, then renames it over ``path``. The
    temporary file is this process's own (several processes of one study write the same files)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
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
    """Writes ``state`` (plain data: tensors, lists, dicts, scalars) with ``torch.save``."""
    atomic_write(Path(run_dir) / CHECKPOINT_FILE, lambda f: torch.save({"format": CHECKPOINT_FORMAT, **state}, f))


def load_checkpoint(run_dir: Path) -> dict:
    """The state saved by ``save_checkpoint``, read with ``weights_only=True`` (no code runs).

    Raises:
        CheckpointError: one line naming the file: a pickle of the run's objects (the format before
            2, refused unopened), a damaged or truncated file, or another format.
    """
    path = Path(run_dir) / CHECKPOINT_FILE
    try:
        state = torch.load(path, weights_only=True, map_location="cpu")
    except pickle.UnpicklingError as exc:
        if "weights_only" in str(exc) or "Weights only" in str(exc):
            raise CheckpointError(
                f"{path} is a pickle of Python objects (a paltorch checkpoint before format {CHECKPOINT_FORMAT}, or "
                "not paltorch's): it is not opened, since loading it could run code; start the run again"
            ) from None
        raise CheckpointError(f"{path} is damaged ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
    except Exception as exc:  # a truncated or foreign file: zip, EOF and runtime errors
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise CheckpointError(f"{path} is damaged or truncated ({type(exc).__name__}: {first})") from None
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        found = state.get("format") if isinstance(state, dict) else type(state).__name__
        raise CheckpointError(f"{path} has checkpoint format {found!r}, not {CHECKPOINT_FORMAT}")
    return state


def write_case(
    case_dir: Path, info: dict, rows: dict[str, np.ndarray], qtables: dict[str, torch.Tensor] | None,
    networks: dict[str, torch.Tensor] | None = None,
) -> None:  # fmt: skip
    """The result files of one case: the tabular learner's ``qtables`` or a neural learner's
    ``networks`` (parameters by name); ``case.json`` last, so its presence means the case is complete."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    atomic_write(case_dir / METRICS_FILE, lambda f: np.savez_compressed(f, **rows))
    for name, tensors in ((QTABLES_FILE, qtables), (NETWORKS_FILE, networks)):
        if tensors is not None:
            atomic_write(case_dir / name, lambda f, t=tensors: torch.save({k: v.clone() for k, v in t.items()}, f))
    write_json(case_dir / CASE_FILE, info)
