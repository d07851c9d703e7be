"""Finding what real Robocode battles need: ``java``, ``javac``, ``robocode.jar`` and the data folder.

Debian's ``apt-get install robocode default-jdk-headless`` puts the jars in ``/usr/share/java`` and the
sample robots, battles and config in ``/usr/share/games/robocode`` (spec §18).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

ROBOCODE_JAR = Path("/usr/share/java/robocode.jar")
ROBOCODE_DATA = Path("/usr/share/games/robocode")  # battles/, config/, robots/ (with sample/, sampleteam/)
INSTALL_HINT = "apt-get install robocode default-jdk-headless"


class RobocodeMissing(RuntimeError):
    """A tool real Robocode needs is missing; the message is one line naming it and the fix."""


@dataclass(frozen=True)
class RobocodeTools:
    """Absolute paths of the tools one battle uses."""

    java: Path
    javac: Path
    jar: Path  # robocode.jar (its manifest's Class-Path names the other Robocode jars)
    data: Path  # the package's data folder, copied into each working dir


def find_tools(
    java: str = "java", javac: str = "javac", jar: str | Path = ROBOCODE_JAR, data: str | Path = ROBOCODE_DATA
) -> RobocodeTools:
    """The tools, found on ``PATH`` (``java``, ``javac``: a name or a path) and at ``jar`` and ``data``.

    Raises:
        RobocodeMissing: one line naming every missing tool and ``apt-get install robocode default-jdk-headless``.
    """
    found = {name: shutil.which(name) for name in (java, javac)}
    missing = [f"'{name}' (not on PATH)" for name, path in found.items() if path is None]
    jar, data = Path(jar), Path(data)
    if not jar.is_file():
        missing.append(f"the Robocode jar {jar}")
    if not (data / "robots").is_dir():
        missing.append(f"the Robocode data folder {data} (with robots/)")
    if missing:
        raise RobocodeMissing(f"real Robocode cannot run: missing {', '.join(missing)}; fix: {INSTALL_HINT}")
    return RobocodeTools(Path(found[java]).resolve(), Path(found[javac]).resolve(), jar.resolve(), data.resolve())
