"""``jit.over_battles``: every battle in exactly one range, whatever the thread count."""

from __future__ import annotations

import threading

import numba
import pytest

from paltorch.compiled.arena.jit import over_battles


def _ranges(battles: int, threads: int) -> list[tuple[int, int]]:
    """The ``(lo, hi)`` of every kernel call of ``over_battles`` on ``threads`` threads."""
    ranges, lock = [], threading.Lock()

    def kernel(tag, lo, hi):
        assert tag == "args"  # the arguments come before (lo, hi)
        with lock:
            ranges.append((lo, hi))

    old = numba.get_num_threads()
    try:
        numba.set_num_threads(threads)
        over_battles(kernel, battles, "args")
    finally:
        numba.set_num_threads(old)
    return ranges


@pytest.mark.parametrize("battles", [1, 2, 7, 25, 600])
def test_the_ranges_cover_every_battle_once(battles):
    for threads in sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)}):
        ranges = _ranges(battles, threads)
        assert sorted(b for lo, hi in ranges for b in range(lo, hi)) == list(range(battles)), (threads, ranges)
        assert all(hi > lo for lo, hi in ranges)  # no empty range (each costs a call)
        assert len(ranges) == min(battles, threads)  # one contiguous range per thread
