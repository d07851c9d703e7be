"""The JVM command line of one headless battle on Java 17 (spec §18).

Robocode 1.9.3.9 reflects into JDK internals, which Java 17 closes: the ``--add-opens`` flags open them.
``-DNOSECURITY=true`` turns Robocode's robot sandbox off (run only robots you trust), and
``-DRANDOMSEED`` makes Robocode's own random choices (start positions) repeatable; it is read once per JVM.
"""

from __future__ import annotations

from pathlib import Path

from paltorch.robocode.tools import RobocodeTools

ADD_OPENS = (
    "java.base/sun.net.www.protocol.jar", "java.base/java.lang.reflect", "java.desktop/javax.swing.text",
    "java.desktop/sun.awt", "java.base/java.lang", "java.base/java.util",
)  # fmt: skip
JVM_OPTIONS = (
    "-Xmx512M", "-Djava.awt.headless=true",
    *(arg for package in ADD_OPENS for arg in ("--add-opens", f"{package}=ALL-UNNAMED")),
    "-Dsun.io.useCanonCaches=false", "-DNOSECURITY=true",
)  # fmt: skip


def java_command(
    tools: RobocodeTools, workdir: Path, seed: int, classpath: list[Path], main: str, args: list[str]
) -> list[str]:
    """``java`` with the options, the working dir and the seed; ``classpath`` goes before robocode.jar
    (so that a patched Robocode class there wins)."""
    cp = ":".join(str(p) for p in [*classpath, tools.jar])
    return [str(tools.java), *JVM_OPTIONS, f"-DWORKINGDIRECTORY={workdir}", f"-DRANDOMSEED={seed}", "-cp", cp,
            main, *args]  # fmt: skip
