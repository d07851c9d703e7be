"""Real Robocode for the harness tests: the tools (the tests skip, with the reason, where they are
missing) and a probe team jar built from ``probe/`` (``probe.ProbeTeam``: a leader that sleeps 150 ms in
one turn and a droid that throws an exception)."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import pytest

from paltorch.robocode import RobocodeMissing, RobocodeTools, find_tools

PROBE = Path(__file__).resolve().parent / "probe"


@pytest.fixture(scope="session")
def robocode_tools() -> RobocodeTools:
    """java, javac, robocode.jar and the data folder; skips the test when one is missing."""
    try:
        return find_tools()
    except RobocodeMissing as e:
        pytest.skip(str(e))


@pytest.fixture(scope="session")
def probe_team_jar(robocode_tools, tmp_path_factory) -> Path:
    """``probe_team.jar``: the probe robots compiled for Java 8, with their .properties and the .team file."""
    tmp = tmp_path_factory.mktemp("probe")
    sources = sorted(PROBE.rglob("*.java"))
    subprocess.run([str(robocode_tools.javac), "--release", "8", "-nowarn", "-cp", str(robocode_tools.jar),
                    "-d", str(tmp / "classes"), *map(str, sources)], check=True, capture_output=True)  # fmt: skip
    jar = tmp / "probe_team.jar"
    with zipfile.ZipFile(jar, "w") as z:
        for path in [*(tmp / "classes").rglob("*.class"), *PROBE.rglob("*.properties"), *PROBE.rglob("*.team")]:
            root = tmp / "classes" if path.suffix == ".class" else PROBE
            z.write(path, path.relative_to(root).as_posix())
    return jar
