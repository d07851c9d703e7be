"""The PAL robot's class files: ``robocode/paltorch/*.java`` compiled against Robocode's jar, cached by content."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import tempfile
from pathlib import Path

from paltorch.robocode.build import cache_dir
from paltorch.robocode.tools import find_tools

ROBOCODE_VERSION = "1.9.3.9"
JAVA_RELEASE = "8"  # class files that Robocode runs on any Java >= 8 (RoboRumble's advice)


def compile_sources(sources: list[Path]) -> dict[str, bytes]:
    """The class files of ``sources`` (path in a jar -> bytes), built with ``javac --release 8``
    against Robocode's jar once per content of the sources (in ``build.cache_dir()``). Raises ``RobocodeMissing``
    without a JDK or Robocode, ``RuntimeError`` with javac's first lines when they do not compile."""
    tools = find_tools()
    digest = hashlib.sha256(JAVA_RELEASE.encode())
    for path in sources:
        digest.update(path.name.encode() + path.read_bytes())
    cache = cache_dir() / "robot-classes"
    out = cache / digest.hexdigest()[:16]
    if not (out / ".complete").is_file():
        cache.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=cache))
        cmd = [str(tools.javac), "-nowarn", "--release", JAVA_RELEASE, "-encoding", "UTF-8", "-cp", str(tools.jar),
               "-d", str(tmp), *map(str, sources)]  # fmt: skip
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            shutil.rmtree(tmp, ignore_errors=True)
            first = "; ".join((done.stderr or done.stdout).strip().splitlines()[:3])
            raise RuntimeError(f"javac failed on {sources[0].parent}: {first}")
        (tmp / ".complete").write_text("")
        try:
            tmp.rename(out)
        except OSError:  # another process built it meanwhile
            shutil.rmtree(tmp, ignore_errors=True)
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*.class"))}
