"""Per-battle counter-based random streams, scalar; twin of ``paltorch.arena.rng`` (bit for bit).

A number is a pure function of its key (seed, battle id, purpose, counter, lane): Wellons'
``lowbias32`` chained over the key words in 32-bit lanes held in int64, the multiplications split
so that no int64 product overflows, exactly as the torch version computes it.
"""

from __future__ import annotations

from paltorch.arena.rng import _GOLDEN, _H0, _M1, _M2, _MASK16, _MASK32, EXPLORATION, PROGRAM, SPAWN  # noqa: F401
from paltorch.compiled.arena.jit import jit

_M1_LO, _M1_HI = _M1 & _MASK16, _M1 >> 16
_M2_LO, _M2_HI = _M2 & _MASK16, _M2 >> 16
_TWO_POW_MINUS_53 = 2.0**-53


@jit
def _mul32(h: int, lo: int, hi: int) -> int:
    """``(h * c) mod 2**32`` for ``0 <= h < 2**32``, ``c = lo + 2**16 hi`` (no int64 overflow)."""
    return (h * lo + (((h * hi) & _MASK16) << 16)) & _MASK32


@jit
def _mix32(h: int) -> int:
    """``lowbias32``: a bijective 32-bit mixer."""
    h = h & _MASK32
    h = h ^ (h >> 16)
    h = _mul32(h, _M1_LO, _M1_HI)
    h = h ^ (h >> 15)
    h = _mul32(h, _M2_LO, _M2_HI)
    return h ^ (h >> 16)


@jit
def _fold(w: int) -> int:
    """A 64-bit word folded into 32 bits."""
    return (w & _MASK32) ^ ((w >> 32) & _MASK32)


@jit
def chain(h: int, w: int) -> int:
    """One link of the chain: ``mix(h ^ mix(fold(w) + golden))``."""
    return _mix32(h ^ _mix32(_fold(w) + _GOLDEN))


@jit
def stream_key(seed: int, battle_id: int, purpose: int, counter: int) -> int:
    """The key prefix of (seed, battle id, purpose, counter): ``hash_words`` of the four words."""
    return chain(chain(chain(chain(_H0, seed), battle_id), purpose), counter)


@jit
def uniform_of_key(key: int, lane: int) -> float:
    """The uniform number in ``[0, 1)`` (53 bits, as ``nextDouble``) of ``lane`` under a key prefix."""
    hi = chain(key, 2 * lane)
    lo = chain(key, 2 * lane + 1)
    bits = ((hi >> 5) << 26) | (lo >> 6)
    return float(bits) * _TWO_POW_MINUS_53


@jit
def uniform(seed: int, battle_id: int, purpose: int, counter: int, lane: int) -> float:
    """``paltorch.arena.rng.uniform`` of one key: a uniform number in ``[0, 1)``."""
    return uniform_of_key(stream_key(seed, battle_id, purpose, counter), lane)
