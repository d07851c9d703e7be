"""The PAL robot's class files: ``robocode/paltorch/*.java`` compiled against Robocode's jar, cached by content."""

from __future__ import annotations

from pathlib import Path

from paltorch.robocode.build import compile_java
from paltorch.robocode.tools import find_tools

ROBOCODE_VERSION = "1.9.3.9"
JAVA_RELEASE = "8"  # class files that Robocode runs on any Java >= 8 (RoboRumble's advice)


def compile_sources(sources: list[Path]) -> dict[str, bytes]:
    """The class files of ``sources`` (path in a jar -> bytes), built with ``javac --release 8``
    against Robocode's jar once per content of the sources (``build.compile_java``). Raises
    ``RobocodeMissing`` without a JDK or Robocode, ``RuntimeError`` with javac's last lines when they
    do not compile."""
    out = compile_java(find_tools(), sources, "robot-classes", release=JAVA_RELEASE)
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*.class"))}
