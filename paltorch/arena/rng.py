"""Per-battle random streams: a counter-based hash of (seed, battle id, purpose, counter, lane).

Every random number of the arena (start positions now; robot programs and exploration later) is a
pure function of its key, so a battle draws the same numbers whatever else is in the batch, and
nothing ever reads or advances the global torch RNG (DESIGN §7).

The hash is Wellons' ``lowbias32`` finaliser, chained over the key words, in 32-bit lanes held in
int64 (the multiplications are split so that no int64 product overflows).
"""

from __future__ import annotations

from collections import OrderedDict

import torch
from torch import Tensor

_MASK32 = 0xFFFFFFFF
_MASK16 = 0xFFFF
_M1 = 0x7FEB352D
_M2 = 0x846CA68B
_GOLDEN = 0x9E3779B9  # separates the words of a key

# Purposes: one per consumer, so streams never overlap.
SPAWN = 1
PROGRAM = 2
EXPLORATION = 3
NETWORK_INIT = 4  # the neural learners' initial weights (paltorch.pal.networks)
REPLAY = 5  # the neural learners' replay minibatches (paltorch.pal.buffers)


def _mul32(h: Tensor | int, c: int) -> Tensor | int:
    """``(h * c) mod 2**32`` for ``0 <= h < 2**32`` without int64 overflow (tensors or Python ints)."""
    lo, hi = c & _MASK16, c >> 16
    return (h * lo + (((h * hi) & _MASK16) << 16)) & _MASK32


def _mix32(h: Tensor | int) -> Tensor | int:
    """``lowbias32``: a bijective 32-bit mixer with low bias; a Python int stays an int (no tensor ops)."""
    h = h & _MASK32
    h = h ^ (h >> 16)
    h = _mul32(h, _M1)
    h = h ^ (h >> 15)
    h = _mul32(h, _M2)
    return h ^ (h >> 16)


def _fold(w: Tensor | int) -> Tensor | int:
    """A 64-bit word (a seed) folded into 32 bits."""
    return (w & _MASK32) ^ ((w >> 32) & _MASK32)


def _chain(h: Tensor | int, w: Tensor | int) -> Tensor | int:
    """One link of the chain: ``mix(h ^ mix(fold(w) + golden))``; Python ints stay ints."""
    return _mix32(h ^ _mix32(_fold(w if isinstance(w, Tensor) else int(w)) + _GOLDEN))


_H0 = 0x6A09E667  # the chain's start
_KEY_CACHE: OrderedDict = OrderedDict()  # (id(seed), id(battle_id), purpose) -> refs, versions, key
_KEY_CACHE_SIZE = 16


def stream_keys(seed: Tensor, battle_id: Tensor, purpose: int) -> Tensor:
    """``[B]`` ``hash_words(seed, battle_id, purpose)``, the constant part of every key of a stream.

    Cached while both tensors are the same objects at the same version (an in-place write bumps
    it); the cache holds them, so their ids cannot be reused by other tensors meanwhile.
    """
    slot = (id(seed), id(battle_id), purpose)
    hit = _KEY_CACHE.get(slot)
    if hit is not None and hit[0] is seed and hit[1] is battle_id and hit[2:4] == (seed._version, battle_id._version):
        _KEY_CACHE.move_to_end(slot)
        return hit[4]
    keys = hash_words(seed, battle_id, purpose)
    _KEY_CACHE[slot] = (seed, battle_id, seed._version, battle_id._version, keys)
    if len(_KEY_CACHE) > _KEY_CACHE_SIZE:
        _KEY_CACHE.popitem(last=False)
    return keys


def hash_words(*words: Tensor | int) -> Tensor:
    """Chains ``_mix32`` over the key words (broadcast together); returns uint32 values in int64."""
    h: Tensor | int = _H0
    for w in words:
        h = _chain(h, w.to(torch.int64) if isinstance(w, Tensor) else w)
    return torch.as_tensor(h, dtype=torch.int64)


def uniform(
    seed: Tensor,
    battle_id: Tensor,
    purpose: int,
    counter: Tensor | int,
    lane: Tensor,
    dtype: torch.dtype,
    rows: Tensor | None = None,
) -> Tensor:
    """Uniform numbers in ``[0, 1)`` with 53 random bits, one per key.

    The value for a key is ``hash_words(seed, battle_id, purpose, counter, 2 lane)`` (high bits) and
    ``.. 2 lane + 1`` (low bits); the common prefix of the key is hashed once, on ``[B]``
    (``stream_keys`` caches its constant part).

    Args:
        seed: ``[B]`` int64 seed of each battle.
        battle_id: ``[B]`` int64 id of each battle (its index in the experiment, not the batch).
        purpose: one of ``SPAWN``, ``PROGRAM``, ``EXPLORATION``, ``NETWORK_INIT``, ``REPLAY``.
        counter: ``[B]`` or int, e.g. the round or turn.
        lane: ``[L...]`` int64 lane index within one (battle, purpose, counter), the same lanes for
            every battle; or ``[M, L...]`` with ``rows``, each row's own lanes.
        dtype: result dtype.
        rows: ``[M]`` battle of each row of ``lane`` (e.g. the chosen agents), or None.

    Returns:
        ``[B, L...]`` uniform numbers (``[M, L...]`` with ``rows``).
    """
    counter = counter if isinstance(counter, int) else counter.to(torch.int64)
    if rows is not None:
        prefix = _chain(
            stream_keys(seed, battle_id, purpose)[rows], counter if isinstance(counter, int) else counter[rows]
        )
    else:
        prefix = _chain(stream_keys(seed, battle_id, purpose), counter)  # [B]
    halves = 2 * lane.to(torch.int64)[..., None] + torch.arange(2, device=lane.device)  # [(M,) L..., 2]
    h = _chain(prefix[(...,) + (None,) * (halves.dim() - (rows is not None))], halves)  # [B, L..., 2]
    hi, lo = h[..., 0], h[..., 1]
    bits = ((hi >> 5) << 26) | (lo >> 6)  # 27 + 26 = 53 bits, as java.util.Random.nextDouble
    return bits.to(torch.float64).mul_(2.0**-53).to(dtype)
