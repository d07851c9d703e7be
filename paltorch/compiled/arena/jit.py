"""The one decorator of the compiled engine's functions (DESIGN §2a).

``fastmath=False`` keeps IEEE semantics, so scalar float64 arithmetic gives the same bits in every
battle and on every thread count; ``cache=True`` writes the machine code next to the sources
(``__pycache__``) so that later processes load it in seconds; ``error_model="numpy"`` lets a
division by zero give inf / NaN as in Java instead of raising. ``_nrt=False`` turns numba's
reference counting off: the kernels never allocate (every buffer is preallocated), and with it on,
every call that passes the state namedtuples increfs and decrefs each of their arrays. perf put
73% of the arena turn in ``NRT_incref`` / ``NRT_decref``; without them the arena kernel ran 5.3x
faster (B = 600, one thread, 7,700 -> 40,800 battle-turns/s, the same machine under the same load).
``pipeline_class=PalCompiler`` (``paltorch.compiled.arena.compiler``): numba's pipeline with an inliner
that does not deep-copy and a lowering that reads the state namedtuples field by field, which cut
the fused loop's compile about 3x (``docs/performance.md`` section 13).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba

from paltorch.compiled.arena.compiler import PalCompiler

jit = numba.njit(cache=True, fastmath=False, error_model="numpy", pipeline_class=PalCompiler, _nrt=False)  # per-battle scalar functions
jit_parallel = numba.njit(cache=True, fastmath=False, error_model="numpy", pipeline_class=PalCompiler, parallel=True, _nrt=False)  # prange over battles
# Per-battle functions that take the state namedtuples (ArenaArrays has ~50 arrays): inlined into
# their caller at numba-IR level. Compiled on its own, each such function costs 1-3 s of compile
# time whatever its size (its signature is hundreds of flattened arguments); inlined, a kernel pays
# that once.
jit_inline = numba.njit(cache=True, fastmath=False, error_model="numpy", pipeline_class=PalCompiler, inline="always", _nrt=False)

# Kernels over a range of battles release the GIL, so that ``over_battles`` runs them on threads.
# (A numba ``prange`` kernel that takes these namedtuples takes minutes to compile: measured 165 s
# for a trivial body on this machine, against about 10 s for this serial form.)
jit_nogil = numba.njit(cache=True, fastmath=False, error_model="numpy", pipeline_class=PalCompiler, nogil=True, _nrt=False)

_POOL: list[ThreadPoolExecutor] = []


def over_battles(kernel, num_battles: int, *args) -> None:
    """``kernel(*args, lo, hi)`` over battles ``[0, num_battles)`` split into ``numba.get_num_threads()``
    contiguous ranges, run on that many threads (battles are independent, so the result is the
    same for every thread count)."""
    threads = min(numba.get_num_threads(), num_battles)
    if threads <= 1:
        kernel(*args, 0, num_battles)
        return
    if not _POOL:
        _POOL.append(ThreadPoolExecutor(max_workers=numba.config.NUMBA_NUM_THREADS))
    bounds = [num_battles * t // threads for t in range(threads + 1)]
    futures = [_POOL[0].submit(kernel, *args, bounds[t], bounds[t + 1]) for t in range(1, threads)]
    kernel(*args, bounds[0], bounds[1])
    for f in futures:
        f.result()
