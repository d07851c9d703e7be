"""The one decorator of the compiled engine's functions (DESIGN §2a).

``fastmath=False`` keeps IEEE semantics, so scalar float64 arithmetic gives the same bits in every
battle and on every thread count; ``cache=True`` writes the machine code next to the sources
(``__pycache__``) so that later processes load it in well under a second; ``error_model="numpy"``
lets a division by zero give inf / NaN as in Java instead of raising.
"""

from __future__ import annotations

import numba

jit = numba.njit(cache=True, fastmath=False, error_model="numpy")  # per-battle scalar functions
jit_parallel = numba.njit(cache=True, fastmath=False, error_model="numpy", parallel=True)  # prange over battles
