"""The compiled engine's thread count (numba's), set together with torch's by the training run."""

from __future__ import annotations

import numba


def set_threads(threads: int | None) -> None:
    """Runs the compiled kernels' ``prange`` loops on ``threads`` threads (None keeps the count).

    Battles are independent and each is scalar code, so the results do not depend on the count.
    """
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))


def get_threads() -> int:
    """The compiled kernels' thread count."""
    return numba.get_num_threads()
