"""The classes a battle runs, built once into a cache folder: ``PalBattle`` (``robocode/runner/PalBattle.java``,
compiled with ``javac``, rebuilt when the source changes) and, optionally, a patched ``Battle`` class.

Why the patch: Robocode 1.9.3.9 starts each robot's thread for a round (``RobotPeer.startRound``) and only
then waits on the robot's monitor for it to take its first action, for ``min(300 * cpu constant, 10 s)``.
A robot that gets there first sends its signal before the wait begins; the wait then runs to its end (a
lost wake-up). With the 50 ms CPU constant that is 10 s, often once per round. ``patched_battle`` writes a
copy of ``net.sf.robocode.battle.Battle`` with the 10 s cap (a constant used only there) replaced, which,
put before robocode.jar on the class path, bounds each such stall. A robot that takes longer than the cap
to start is not stopped: Robocode logs that it "still has not started" and goes on.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import struct
import subprocess
import tempfile
import zipfile
from pathlib import Path

from paltorch.robocode.tools import RobocodeTools

RUNNER_SOURCE = Path(__file__).resolve().parents[2] / "robocode" / "runner" / "PalBattle.java"
RUNNER_MAIN = "PalBattle"
BATTLE_CLASS = "net/sf/robocode/battle/Battle.class"
BATTLE_JAR = "robocode.battle-1.9.3.9.jar"  # beside robocode.jar
START_WAIT_CAP_NS = 10_000_000_000  # Battle.initializeRound: min(300 * cpuConstant, 10 s)


def cache_dir() -> Path:
    """``$PALTORCH_CACHE/robocode``, else ``$XDG_CACHE_HOME/paltorch/robocode`` (``~/.cache``)."""
    if os.environ.get("PALTORCH_CACHE"):
        return Path(os.environ["PALTORCH_CACHE"]) / "robocode"
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "paltorch" / "robocode"


def _publish(build: Path, target: Path) -> Path:
    """Moves a finished build folder into place (another process may have been first: keep its copy)."""
    try:
        build.rename(target)
    except OSError:
        shutil.rmtree(build, ignore_errors=True)
    return target


def compile_java(
    tools: RobocodeTools, sources: list[Path], prefix: str, release: str | None = None, cache: Path | None = None
) -> Path:
    """The folder of ``sources``' class files, compiled with ``javac`` against ``tools.jar`` once per
    content of the sources (and the jar, javac and ``release``): ``<cache>/<prefix>-<digest>``.

    Raises:
        RuntimeError: javac failed (its last output lines in the message).
    """
    digest = hashlib.sha256(str(tools.jar).encode() + str(tools.javac).encode() + (release or "").encode())
    for source in sources:
        digest.update(source.name.encode() + source.read_bytes())
    root = cache or cache_dir()
    target = root / f"{prefix}-{digest.hexdigest()[:16]}"
    if (target / ".complete").is_file():
        return target
    root.mkdir(parents=True, exist_ok=True)
    build = Path(tempfile.mkdtemp(prefix="build.", dir=root))
    options = ["--release", release] if release else []
    proc = subprocess.run([str(tools.javac), "-nowarn", *options, "-encoding", "UTF-8", "-cp", str(tools.jar),
                           "-d", str(build), *map(str, sources)], capture_output=True, text=True)  # fmt: skip
    if proc.returncode != 0:
        shutil.rmtree(build, ignore_errors=True)
        tail = " | ".join((proc.stderr or proc.stdout).strip().splitlines()[-5:])
        raise RuntimeError(f"javac {sources[0].name} failed (exit {proc.returncode}): {tail}")
    (build / ".complete").write_text("")
    return _publish(build, target)


def compiled_runner(tools: RobocodeTools, source: Path = RUNNER_SOURCE, cache: Path | None = None) -> Path:
    """The folder holding ``PalBattle.class``, compiled against ``tools.jar`` when the source is new.

    Raises:
        RuntimeError: javac failed (its last output lines in the message).
    """
    return compile_java(tools, [source], "runner", cache=cache)


def patched_battle(tools: RobocodeTools, start_wait_ms: int, cache: Path | None = None) -> Path:
    """A class-path folder with Robocode's ``Battle`` class whose round-start wait is capped at
    ``start_wait_ms`` instead of 10 s.

    Raises:
        RuntimeError: the jar's class does not hold the constant exactly once (another Robocode version).
    """
    jar = tools.jar.parent / BATTLE_JAR
    target = (cache or cache_dir()) / f"battle-wait-{start_wait_ms}ms"
    if (target / BATTLE_CLASS).is_file():
        return target
    with zipfile.ZipFile(jar) as z:
        code = z.read(BATTLE_CLASS)
    old = b"\x05" + struct.pack(">q", START_WAIT_CAP_NS)  # a CONSTANT_Long pool entry
    if code.count(old) != 1:
        raise RuntimeError(f"{jar}: {BATTLE_CLASS} does not hold the 10 s round-start wait once; not patched")
    new = b"\x05" + struct.pack(">q", start_wait_ms * 1_000_000)
    target.parent.mkdir(parents=True, exist_ok=True)
    build = Path(tempfile.mkdtemp(prefix="build.", dir=target.parent))
    (build / BATTLE_CLASS).parent.mkdir(parents=True)
    (build / BATTLE_CLASS).write_bytes(code.replace(old, new))
    return _publish(build, target)
