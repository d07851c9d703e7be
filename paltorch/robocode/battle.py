"""One real Robocode battle, headless, in its own JVM: ``play_battle``."""

from __future__ import annotations

import json
import subprocess
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

from paltorch.robocode.build import RUNNER_MAIN, compiled_runner, patched_battle
from paltorch.robocode.jvm import java_command
from paltorch.robocode.results import BattleResult, battle_result
from paltorch.robocode.tools import RobocodeTools, find_tools
from paltorch.robocode.workdir import CPU_CONSTANT_MS, make_workdir

START_WAIT_MS = 500  # round-start wait cap (build.py); a stock install here (a measured ~3 ms constant) waits 0.9 s
EXIT_NO_MATCH = 3


class RobocodeBattleError(RuntimeError):
    """A battle failed or a selected name matched no robot; one line, with the JVM's last stderr lines."""


def play_battle(
    selected: Sequence[str],
    rounds: int,
    seed: int,
    jars: Iterable[str | Path] = (),
    workdir: str | Path | None = None,
    cpu_constant_ms: float | None = CPU_CONSTANT_MS,
    timeout_s: float = 600.0,
    field: tuple[int, int] = (800, 600),
    start_wait_ms: int | None = START_WAIT_MS,
    tools: RobocodeTools | None = None,
) -> BattleResult:
    """Plays ``rounds`` rounds of the robots or teams ``selected`` (as Robocode names them:
    ``"sampleteam.MyFirstTeam"``, ``"pal.PalTeam*"`` for a development version) in one JVM with
    ``-DRANDOMSEED=seed``.

    Args:
        jars: robot or team jars, copied into the working dir's ``robots/``.
        workdir: a Robocode working dir to create or reuse; None: a fresh temporary one, removed after.
        cpu_constant_ms: each robot's time allowance per turn; None: Robocode measures its own.
        timeout_s: the JVM is killed after this long.
        field: the battlefield's width and height.
        start_wait_ms: the cap of Robocode's round-start wait (``build.py``); None: Robocode's own
            ``min(300 * cpu constant, 10 s)``.
        tools: from ``find_tools()`` when None.

    Raises:
        RobocodeMissing: java, javac, robocode.jar or the data folder is missing.
        RobocodeBattleError: no robot matched a selected name, the JVM failed or ran past ``timeout_s``.
    """
    if rounds < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    if not selected:
        raise ValueError("selected is empty: name at least one robot or team")
    tools = tools or find_tools()
    classpath = [compiled_runner(tools)]
    if start_wait_ms is not None:
        classpath.insert(0, patched_battle(tools, start_wait_ms))
    selection = ",".join(s.strip() for s in selected)
    with tempfile.TemporaryDirectory(prefix="palbattle.") as tmp:
        wd = make_workdir(Path(tmp) / "wd" if workdir is None else workdir, jars, cpu_constant_ms, tools.data)
        out = Path(tmp) / "battle.json"
        args = [str(wd), selection, str(rounds), str(out), str(field[0]), str(field[1])]
        cmd = java_command(tools, wd, seed, classpath, RUNNER_MAIN, args)
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, cwd=tmp)
        except subprocess.TimeoutExpired as e:
            tail = _tail(e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else e.stderr)
            raise RobocodeBattleError(f"Robocode battle {selection} ran past {timeout_s:g} s{tail}") from None
        process_s = time.perf_counter() - t0
        if proc.returncode == EXIT_NO_MATCH:
            raise RobocodeBattleError(_tail(proc.stderr, 1).lstrip(": ") or f"no robot matched {selection}")
        if proc.returncode != 0 or not out.is_file():
            raise RobocodeBattleError(
                f"Robocode battle {selection} failed (exit {proc.returncode}){_tail(proc.stderr)}"
            )
        record = json.loads(out.read_text())
    return battle_result(record, tuple(selected), seed, process_s)


def _tail(stderr: str | None, lines: int = 5) -> str:
    """The last non-empty lines of ``stderr`` on one line, after ``": "`` (empty when there are none)."""
    kept = [ln.strip() for ln in (stderr or "").splitlines() if ln.strip()][-lines:]
    return ": " + " | ".join(kept) if kept else ""
