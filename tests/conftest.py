"""Shared fixtures: the copied Robocode traces and small arenas; the compiled engine's warm-up.

The first use of the compiled engine compiles its kernels (minutes on a 2-core machine, then
cached). When the selected tests include some that run the engine, the session starts
``python -m paltorch.compiled.warmup`` in a subprocess at once, runs the tests that need no
compiled env kernel first (on the other core), and makes the first test that does need it wait for
the warm-up, so that nothing is compiled twice. ``PALTORCH_NO_WARMUP=1`` turns this off.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("RL_WARNINGS", "0")

# Test modules that never run the compiled engine's kernels: they run first, beside the warm-up.
_TORCH_ONLY = ("tests/arena/", "tests/robots/", "tests/report/", "tests/metrics/test_energy_derivative.py",
               "tests/metrics/test_rounds.py", "tests/pal/", "tests/test_boundaries.py", "tests/test_conf.py",
               "tests/compiled/")  # fmt: skip  (tests/compiled compiles its own small kernels)
# Under those folders, but they run the env and fused kernels: they wait for the warm-up.
_NEEDS_ENV_KERNELS = ("tests/compiled/test_loop.py", "tests/pal/test_learning.py")
_WARMUP: dict[str, subprocess.Popen] = {}


def _torch_only(item) -> bool:
    path = Path(str(item.fspath)).resolve().relative_to(Path(__file__).resolve().parents[1]).as_posix()
    return path.startswith(_TORCH_ONLY) and not path.startswith(_NEEDS_ENV_KERNELS)


def pytest_collection_modifyitems(session, config, items) -> None:
    items.sort(key=lambda item: not _torch_only(item))  # stable: the torch-only tests first, in order
    needed = any(not _torch_only(item) for item in items)
    if needed and os.environ.get("PALTORCH_NO_WARMUP") != "1" and not config.option.collectonly:
        root = Path(__file__).resolve().parents[1]
        _WARMUP["proc"] = subprocess.Popen(
            [sys.executable, "-m", "paltorch.compiled.warmup"], cwd=root,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip


def pytest_runtest_setup(item) -> None:
    proc = _WARMUP.pop("proc", None) if not _torch_only(item) else None
    if proc is not None:
        proc.wait()  # the kernels are in numba's cache now (a failed warm-up only costs the compile here)

TRACE_DIR = Path(__file__).parent / "data" / "robocode"


@pytest.fixture
def trace_dir() -> Path:
    return TRACE_DIR
