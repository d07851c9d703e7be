"""A Robocode working dir: ``battles/``, ``config/`` and ``robots/`` copied from the package's data.

``robocode.cpu.constant`` (in ``config/robocode.properties``) is each robot's time allowance per turn, in
ns. A fresh install measures it at start (about 3 ms here); on a busy 2-core machine robots then skip turns
("SYSTEM: <robot> skipped turn <t>"), so battles default to 50 ms, as the validation runs use.

Robot and team jars go into ``robots/``. Robocode 1.9.3.9 keeps what it found there in
``robots/robot.database`` and rescans ``robots/`` at start: a new jar, or a jar replaced under the same
name, was found with the old database in place (checked with a probe team). The database is still dropped
whenever a jar is added or replaced, so that nothing stale can be read from it (a rebuild costs well under
a second). A jar's robots keep their data files in ``robots/.data/<package>/``;
Robocode never replaces a data file once it is there, so a re-deployed jar keeps the old files in a reused
working dir (a fresh one per battle, the default of ``play_battle``, has none).
"""

from __future__ import annotations

import filecmp
import shutil
from collections.abc import Iterable
from pathlib import Path

from paltorch.robocode.tools import ROBOCODE_DATA

COPIED = ("battles", "config", "robots")  # what a battle reads from the data folder
CPU_CONSTANT_MS = 50.0
DATABASE = "robot.database"


def make_workdir(
    path: str | Path,
    jars: Iterable[str | Path] = (),
    cpu_constant_ms: float | None = CPU_CONSTANT_MS,
    data: str | Path = ROBOCODE_DATA,
) -> Path:
    """The working dir at ``path``: created from ``data`` where it has no ``robots/`` yet (copied,
    made writable), with ``robocode.cpu.constant`` set (None: Robocode measures its own) and ``jars``
    copied into ``robots/``.

    Raises:
        FileNotFoundError: a jar does not exist.
    """
    wd = Path(path).resolve()
    jars = [Path(j) for j in jars]
    for jar in jars:
        if not jar.is_file():
            raise FileNotFoundError(f"robot jar {jar} not found")
    if not (wd / "robots").is_dir():
        wd.mkdir(parents=True, exist_ok=True)
        for name in COPIED:
            if (Path(data) / name).is_dir():
                shutil.copytree(Path(data) / name, wd / name, dirs_exist_ok=True)
        for p in [wd, *wd.rglob("*")]:
            p.chmod(p.stat().st_mode | 0o200)
    set_cpu_constant(wd, cpu_constant_ms)
    for jar in jars:
        add_jar(wd, jar)
    return wd


def set_cpu_constant(workdir: Path, cpu_constant_ms: float | None) -> None:
    """Writes ``robocode.cpu.constant`` (ns) into ``config/robocode.properties``; None removes it."""
    props = workdir / "config" / "robocode.properties"
    props.parent.mkdir(parents=True, exist_ok=True)
    old = props.read_text().splitlines() if props.exists() else []
    lines = [ln for ln in old if not ln.startswith("robocode.cpu.constant=")]
    if cpu_constant_ms is not None:
        lines.append(f"robocode.cpu.constant={round(cpu_constant_ms * 1e6)}")
    props.write_text("\n".join(lines) + "\n")


def add_jar(workdir: Path, jar: Path) -> Path:
    """Copies ``jar`` into ``robots/`` unless the same file is there; a new or changed jar drops the robot
    database (Robocode rebuilds it on its next start)."""
    target = workdir / "robots" / jar.name
    if target.is_file() and filecmp.cmp(jar, target, shallow=False):
        return target
    shutil.copyfile(jar, target)
    (workdir / "robots" / DATABASE).unlink(missing_ok=True)
    return target
