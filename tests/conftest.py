"""Shared fixtures: the copied Robocode traces and small arenas; the compiled engine's warm-up.

The first use of the compiled engine compiles its kernels (minutes on a 2-core machine, then
cached). When the selected tests include some that run the engine, the session starts
``python -m paltorch.compiled.warmup`` at once, its two parts (``--part fused`` and ``--part
engine``) in two subprocesses, runs the tests that need no compiled env kernel first (beside it),
and makes the first test that does need it wait for the warm-up, so that nothing is compiled twice.
The warm-up processes hold an exclusive ``flock`` on a lock file while they run, and a test that
needs the kernels takes a shared lock on it first: so with pytest-xdist (``-n 2``, the default in
``pyproject.toml``) the controller starts one warm-up and every worker waits for it.
``PALTORCH_NO_WARMUP=1`` turns this off.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("RL_WARNINGS", "0")

# Test modules that never run the compiled engine's kernels: they run first, beside the warm-up
# (tests/compiled compiles its own small kernels; tests/robocode/test_battle.py plays real Robocode only).
_TORCH_ONLY = ("tests/arena/", "tests/robots/", "tests/report/", "tests/metrics/test_energy_derivative.py",
               "tests/metrics/test_rounds.py", "tests/pal/", "tests/test_boundaries.py", "tests/test_conf.py",
               "tests/compiled/", "tests/robocode/test_battle.py", "tests/robocode/test_java_rules.py")  # fmt: skip
# Under those folders, but they run the env and fused kernels: they wait for the warm-up.
_NEEDS_ENV_KERNELS = ("tests/compiled/test_loop.py", "tests/pal/test_learning.py", "tests/robots/test_match.py")
_LOCK_ENV = "PALTORCH_WARMUP_LOCK"  # the lock file's path, inherited by xdist workers
_WAITED: list[bool] = []
_CREATED: list[str] = []  # lock files this process made (removed at its end)


def _torch_only(item) -> bool:
    path = Path(str(item.fspath)).resolve().relative_to(Path(__file__).resolve().parents[1]).as_posix()
    return path.startswith(_TORCH_ONLY) and not path.startswith(_NEEDS_ENV_KERNELS)


def _start_warmup() -> None:
    """Starts the warm-up's two parts in two subprocesses (two cores) that hold an exclusive lock on a
    fresh lock file until both have exited."""
    fd, path = tempfile.mkstemp(prefix="paltorch-warmup.", suffix=".lock")
    fcntl.flock(fd, fcntl.LOCK_EX)
    for part in ("fused", "engine,match"):  # PARTS and the match kernel (not imported here: no numba yet)
        subprocess.Popen(
            [sys.executable, "-m", "paltorch.compiled.warmup", "--part", part], cwd=Path(__file__).resolve().parents[1],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(fd,),
        )  # fmt: skip
    os.close(fd)  # the children's copies of the descriptor keep the lock
    os.environ[_LOCK_ENV] = path
    _CREATED.append(path)


def _xdist_controller(config) -> bool:
    return not hasattr(config, "workerinput") and bool(getattr(config.option, "numprocesses", None))


def _warmup_wanted(config) -> bool:
    return os.environ.get("PALTORCH_NO_WARMUP") != "1" and not config.option.collectonly


def pytest_configure(config) -> None:
    if _xdist_controller(config) and _warmup_wanted(config):  # the controller collects nothing: start it now
        _start_warmup()


def pytest_unconfigure(config) -> None:
    for path in _CREATED:
        Path(path).unlink(missing_ok=True)


def pytest_collection_modifyitems(session, config, items) -> None:
    items.sort(key=lambda item: not _torch_only(item))  # stable: the torch-only tests first, in order
    needed = any(not _torch_only(item) for item in items)
    in_xdist = hasattr(config, "workerinput") or _xdist_controller(config)
    if needed and not in_xdist and _warmup_wanted(config):
        _start_warmup()


def pytest_runtest_setup(item) -> None:
    path = os.environ.get(_LOCK_ENV)
    if path and not _WAITED and not _torch_only(item):
        _WAITED.append(True)
        with open(path) as f:  # blocks until the warm-up has exited (a failed one only costs the compile here)
            fcntl.flock(f, fcntl.LOCK_SH)


TRACE_DIR = Path(__file__).parent / "data" / "robocode"


@pytest.fixture
def trace_dir() -> Path:
    return TRACE_DIR
