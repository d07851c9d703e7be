"""Java's ``StrictMath.atan2`` and ``StrictMath.hypot`` (fdlibm), scalar (spec §9.3).

PLACEHOLDER while the port is written: the C library's functions (1 ulp from Java's at times).
"""

from __future__ import annotations

import math

from paltorch.compiled.arena.jit import jit


@jit
def atan2(y: float, x: float) -> float:
    """``StrictMath.atan2(y, x)``."""
    return math.atan2(y, x)


@jit
def hypot(x: float, y: float) -> float:
    """``StrictMath.hypot(x, y)``."""
    return math.hypot(x, y)
