"""Shared fixtures: the copied Robocode traces and small arenas; the compiled engine's warm-up.

The first use of the compiled engine compiles its kernels (about a minute per warm-up part on a
2-core machine, then cached). When the selected tests include some that run the engine, the session
starts ``python -m paltorch.compiled.warmup``'s parts at once in two subprocesses (``fused`` then
``match`` in one, ``engine`` in the other: about 115 s and 65 s of CPU), runs the tests that need no
compiled kernel first (beside them), and makes each test that needs a part wait for it, so that
nothing is compiled twice. Each part has a lock file, on which its subprocess holds an exclusive
``flock`` until the part is compiled; a test takes a shared lock on the parts it needs first (the
env and the fused loop: ``fused`` and ``engine``; the MyFirstTeam match kernel's users: ``match``
too). So with pytest-xdist (``-n 2``, the default in ``pyproject.toml``) the controller starts one
warm-up and every worker waits for it. ``PALTORCH_NO_WARMUP=1`` turns this off.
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
# They run the MyFirstTeam match kernel (Match, play, scripts/battle.py, scripts/bench_robocode.py): they wait for it too.
_NEEDS_MATCH_KERNEL = ("tests/robots/test_match.py", "tests/test_battle_script.py", "tests/test_bench_robocode.py")
_WARMUP_PROCESSES = (("fused", "match"), ("engine",))  # the warm-up's parts, per subprocess, in order
_LOCK_ENV = "PALTORCH_WARMUP_LOCKS"  # "part=path;..." of the parts' lock files, inherited by xdist workers
# A warm-up subprocess: compiles its parts in order, releasing each part's lock (its descriptor) when it is done.
_WARMUP_CHILD = (
    "import os, sys\n"
    "from paltorch.compiled.warmup import warm\n"
    "for part, fd in zip(sys.argv[1].split(','), sys.argv[2].split(',')):\n"
    "    warm((part,))\n"
    "    os.close(int(fd))\n"
)
_WAITED: set[str] = set()  # the parts this process has waited for
_CREATED: list[str] = []  # lock files this process made (removed at its end)


def _path(item) -> str:
    return Path(str(item.fspath)).resolve().relative_to(Path(__file__).resolve().parents[1]).as_posix()


def _torch_only(item) -> bool:
    path = _path(item)
    return path.startswith(_TORCH_ONLY) and not path.startswith(_NEEDS_ENV_KERNELS)


def _parts_needed(item) -> tuple[str, ...]:
    """The warm-up parts a test waits for: none for a torch-only test."""
    if _torch_only(item):
        return ()
    return ("fused", "engine", "match") if _path(item).startswith(_NEEDS_MATCH_KERNEL) else ("fused", "engine")


def _start_warmup() -> None:
    """Starts the warm-up's subprocesses (``_WARMUP_PROCESSES``, two cores); each holds an exclusive lock
    on a fresh lock file per part until that part is compiled."""
    root, locks = Path(__file__).resolve().parents[1], {}
    for parts in _WARMUP_PROCESSES:
        fds = []
        for part in parts:
            fd, path = tempfile.mkstemp(prefix=f"paltorch-warmup-{part}.", suffix=".lock")
            fcntl.flock(fd, fcntl.LOCK_EX)
            fds.append(fd)
            locks[part] = path
            _CREATED.append(path)
        argv = [sys.executable, "-c", _WARMUP_CHILD, ",".join(parts), ",".join(map(str, fds))]
        subprocess.Popen(argv, cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=fds)
        for fd in fds:
            os.close(fd)  # the child's copies of the descriptors keep the locks
    os.environ[_LOCK_ENV] = ";".join(f"{part}={path}" for part, path in locks.items())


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
    items.sort(key=lambda item: len(_parts_needed(item)))  # stable: torch-only tests, then the env's, then the match's
    needed = any(not _torch_only(item) for item in items)
    in_xdist = hasattr(config, "workerinput") or _xdist_controller(config)
    if needed and not in_xdist and _warmup_wanted(config):
        _start_warmup()


def pytest_runtest_setup(item) -> None:
    locks = dict(entry.split("=", 1) for entry in os.environ.get(_LOCK_ENV, "").split(";") if entry)
    for part in _parts_needed(item):
        if part in locks and part not in _WAITED:
            _WAITED.add(part)
            with open(locks[part]) as f:  # blocks until the part is compiled (a failed one only costs the compile here)
                fcntl.flock(f, fcntl.LOCK_SH)


TRACE_DIR = Path(__file__).parent / "data" / "robocode"


@pytest.fixture
def trace_dir() -> Path:
    return TRACE_DIR
