"""Where the compiled engine's compile time goes: numba's compile events, per function.

    NUMBA_CACHE_DIR=$(mktemp -d) python scripts/probes/compile_events.py [fused,engine]

Runs ``paltorch.compiled.warmup``'s parts with a listener on numba's ``numba:compile`` events and
prints, per compiled function, the seconds spent compiling it inclusive of the functions it
compiled on the way (callees that are not inlined) and exclusive of them, and how many signatures
were compiled. Give it an empty ``NUMBA_CACHE_DIR``: with a warm cache nothing compiles. Functions
decorated ``jit_inline`` never appear on their own: their cost is in the function they are inlined into.
"""

from __future__ import annotations

import sys
import time
from collections import defaultdict
from pathlib import Path

from numba.core import event

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


class CompileTimes(event.Listener):
    """Inclusive and exclusive seconds of every ``numba:compile`` event (they nest)."""

    def __init__(self) -> None:
        self.stack: list[list] = []
        self.rows: list[tuple[str, float, float]] = []  # (function, inclusive s, exclusive s)

    def on_start(self, ev) -> None:
        f = ev.data["dispatcher"].py_func
        self.stack.append([f"{f.__module__}.{f.__qualname__}", time.perf_counter(), 0.0])

    def on_end(self, ev) -> None:
        name, t0, children = self.stack.pop()
        dt = time.perf_counter() - t0
        if self.stack:
            self.stack[-1][2] += dt
        self.rows.append((name, dt, dt - children))


def main(argv: list[str]) -> int:
    from paltorch.compiled.warmup import PARTS, warm

    parts = tuple(argv[0].split(",")) if argv else PARTS
    times = CompileTimes()
    event.register("numba:compile", times)
    seconds = warm(parts)
    inclusive, exclusive, count = defaultdict(float), defaultdict(float), defaultdict(int)
    for name, inc, exc in times.rows:
        inclusive[name] += inc
        exclusive[name] += exc
        count[name] += 1
    print(f"{', '.join(parts)}: {seconds:.1f} s, {len(times.rows)} compiles, {sum(exclusive.values()):.1f} s in them")
    print(f"{'exclusive s':>12} {'inclusive s':>12} {'signatures':>10}  function")
    for name in sorted(exclusive, key=exclusive.get, reverse=True)[:20]:
        print(f"{exclusive[name]:12.2f} {inclusive[name]:12.2f} {count[name]:10d}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
