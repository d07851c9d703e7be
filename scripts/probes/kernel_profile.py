"""Probe (a tool, not engine code): where the fused training loop's time goes, by compiled function,
and its speed by CPU time.

perf sees a numba kernel's samples as raw addresses. This plays ``experiment=paper``'s 24 cases in
the fused loop (``FusedLoop``, one thread) and writes the address, size and name of every function
of the loop kernel's library (sizes from the object code in numba's cache file, addresses from the
loaded library); ``--report`` maps ``perf``'s samples onto them. Functions the kernel inlined count
as the kernel (``loop._play_range``).

    perf record -F 999 -o /tmp/fused.data python scripts/probes/kernel_profile.py --seconds 40 --map /tmp/fused.map
    python scripts/probes/kernel_profile.py --report /tmp/fused.data --map /tmp/fused.map
    python scripts/probes/kernel_profile.py --time --sizes 48 --turns 3000   # battle-turns/s by CPU time

The machine's speed drifts within minutes, so compare two checkouts by alternating ``--time`` runs
(``PYTHONPATH=<checkout>``); the process's CPU time counts only its own thread's work.
"""

from __future__ import annotations

import argparse
import bisect
import collections
import glob
import pickle
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))  # bench.paper_batch


def _fused(b: int):
    """A fused loop over the 24 Table 6 cases x ``b // 24`` replications (``bench.paper_batch``), 300 turns played."""
    from bench import paper_batch

    from paltorch.loops.fused_loop import FusedLoop
    from paltorch.metrics.rounds import RoundRecorder

    env, policy, learner = paper_batch(b, backend="numba")
    env.reset()
    fused = FusedLoop(env, policy, learner, RoundRecorder(b, 1500, 2, 5, env.base_env.float_dtype, env.device))
    fused.play(300)
    return fused


def _object_code(pattern: str) -> bytes:
    """The ELF object of the newest numba cache file matching ``pattern``."""
    files = sorted(glob.glob(pattern), key=lambda f: Path(f).stat().st_mtime)
    if not files:
        raise SystemExit(f"no numba cache file {pattern}: run the compiled engine once first")

    def find(o):
        if isinstance(o, bytes) and o[:4] == b"\x7fELF":
            return o
        for x in o if isinstance(o, (tuple, list)) else ():
            if (r := find(x)) is not None:
                return r
        return None

    return find(pickle.loads(Path(files[-1]).read_bytes()))


def write_map(path: str) -> None:
    """``address size name`` of every function of the loop kernel's library, as loaded in this process."""
    import paltorch.compiled.loop as loop

    library = next(iter(loop._play_range.overloads.values())).library
    with tempfile.NamedTemporaryFile(suffix=".o") as f:
        f.write(_object_code(str(ROOT / "paltorch/compiled/__pycache__/loop._play_range-*.nbc")))
        f.flush()
        symbols = subprocess.run(["nm", "-S", f.name], capture_output=True, text=True, check=True).stdout
    with open(path, "w") as out:
        for line in symbols.splitlines():
            fields = line.split()
            if len(fields) == 4 and fields[2] in "TtWw":
                try:
                    address = library.get_pointer_to_function(fields[3])
                except Exception:  # a local symbol the engine does not export
                    continue
                out.write(f"{address:x} {int(fields[1], 16)} {fields[3]}\n")


def _qualified_name(mangled: str) -> str:
    """``paltorch.compiled.loop._play_range`` of numba's mangled ``_ZN8paltorch8compiled4loop11_play_rangeB...``."""
    rest, parts = mangled.removeprefix("_ZN"), []
    while (m := re.match(r"(\d+)", rest)) is not None:
        size = int(m.group(1))
        parts.append(rest[len(m.group(1)) : len(m.group(1)) + size])
        rest = rest[len(m.group(1)) + size :]
    return ".".join(parts) or mangled


def report(data: str, map_path: str, top: int) -> None:
    """Samples per function: the kernel's functions by the map, everything else by perf's own symbols."""
    spans = sorted((int(a, 16), int(s), n) for a, s, n in (line.split() for line in open(map_path)))
    starts = [s[0] for s in spans]
    text = subprocess.run(["perf", "report", "-i", data, "--sort", "sym", "--stdio"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    shares: collections.Counter = collections.Counter()
    for line in text.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[[.k]\]\s+(\S+)", line)
        if not m:
            continue
        share, symbol = float(m.group(1)), m.group(2)
        if symbol.startswith("0x"):
            k = bisect.bisect_right(starts, int(symbol, 16)) - 1
            if k >= 0 and int(symbol, 16) < spans[k][0] + spans[k][1]:
                symbol = _qualified_name(spans[k][2])
            else:
                symbol = "(other JIT code)"
        shares[symbol] += share
    print(f"{'% of samples':>12}  function")
    for symbol, share in shares.most_common(top):
        print(f"{share:12.1f}  {symbol}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=40.0, help="play this long (profile mode)")
    p.add_argument("--map", default="/tmp/fused.map", help="the function map to write / read")
    p.add_argument("--report", metavar="PERF_DATA", help="map a perf.data of a profile run")
    p.add_argument("--top", type=int, default=30)
    p.add_argument("--time", action="store_true", help="print battle-turns/s by CPU time instead")
    p.add_argument("--sizes", type=int, default=24, help="battles (a multiple of 24)")
    p.add_argument("--turns", type=int, default=3000, help="timed turns (--time)")
    args = p.parse_args(argv)
    if args.report:
        report(args.report, args.map, args.top)
        return 0
    if args.sizes < 24 or args.sizes % 24:
        p.error(f"--sizes: a multiple of 24 (the paper's cases), got {args.sizes}")
    import numba

    numba.set_num_threads(1)
    fused = _fused(args.sizes)
    if args.time:
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(max(args.turns // 500, 1)):
            fused.play(500)
        turns = max(args.turns // 500, 1) * 500 * args.sizes
        print(f"B={args.sizes} 1 thread: {turns / (time.process_time() - c0):,.0f} battle-turns/s by CPU time, "
              f"{turns / (time.perf_counter() - w0):,.0f} by wall time")  # fmt: skip
        return 0
    write_map(args.map)
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < args.seconds:
        fused.play(100)
    print(f"wrote {args.map}; now: python {sys.argv[0]} --report <perf.data> --map {args.map}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
