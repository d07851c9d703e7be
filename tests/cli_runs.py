"""Many command lines of one script for the price of one interpreter start.

Starting a Python process that imports torch, tensordict and torchrl costs about 10 s of CPU on the
2-core CI machine, and the bad-input tests of the scripts each need a process of their own (an exit
status, a stderr). ``run_many`` starts ONE process that imports the modules named in ``preload``
and then forks a child per command line: each child runs the script as ``python script args``
would (``runpy`` as ``__main__``, its own ``sys.argv``, the script's folder first on ``sys.path``),
with its stdout and stderr on files, and ends with the script's exit status. The children share
the parent's imported modules and nothing else: each starts from the same state.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class ScriptRun:
    args: list[str]
    returncode: int
    stdout: str
    stderr: str


def run_many(
    script: str, argvs: list[list[str]], preload: tuple[str, ...] = (), timeout: float = 600
) -> list[ScriptRun]:
    """``python script *args`` for every ``args`` in ``argvs`` (from the project's root), in forks of one
    process that imported ``preload`` first."""
    request = json.dumps({"script": str(ROOT / script), "argvs": argvs, "preload": list(preload)})
    out = subprocess.run([sys.executable, __file__], input=request, capture_output=True, text=True, cwd=ROOT,
                         timeout=timeout)  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    return [ScriptRun(**r) for r in json.loads(out.stdout)]


def _child(script: str, args: list[str], out_path: str, err_path: str) -> None:
    """Runs in the fork: the script as ``__main__`` with stdout / stderr on files; never returns."""
    import runpy

    code = 0
    with open(out_path, "w") as out, open(err_path, "w") as err:
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        sys.argv = [script, *args]
        sys.path.insert(0, str(Path(script).parent))
        try:
            runpy.run_path(script, run_name="__main__")
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
            if not isinstance(exc.code, int | None):
                print(exc.code, file=sys.stderr)
        except BaseException:  # an uncaught exception: what the interpreter would print, status 1
            import traceback

            traceback.print_exc()
            code = 1
        sys.stdout.flush()
        sys.stderr.flush()
    os._exit(code)


def _serve() -> None:
    import importlib
    import tempfile

    request = json.loads(sys.stdin.read())
    for name in request["preload"]:
        importlib.import_module(name)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, args in enumerate(request["argvs"]):
            out_path, err_path = f"{tmp}/{k}.out", f"{tmp}/{k}.err"
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(request["script"], args, out_path, err_path)
            _, status = os.waitpid(pid, 0)
            results.append({"args": args, "returncode": os.waitstatus_to_exitcode(status),
                            "stdout": Path(out_path).read_text(), "stderr": Path(err_path).read_text()})  # fmt: skip
    print(json.dumps(results))


if __name__ == "__main__":
    _serve()
