"""The per-battle streams against a pure-Python oracle of the hash (DESIGN §7): the values are a
function of the key alone, however the batch, the lanes or the constant words are given."""

from __future__ import annotations

import pytest
import torch

from paltorch.arena import rng

M32 = 0xFFFFFFFF


def _mix(h: int) -> int:
    """Wellons' lowbias32, written out once more in plain Python."""
    h &= M32
    h ^= h >> 16
    h = (h * 0x7FEB352D) & M32
    h ^= h >> 15
    h = (h * 0x846CA68B) & M32
    return h ^ (h >> 16)


def _hash(*words: int) -> int:
    h = 0x6A09E667
    for w in words:
        w = (w & M32) ^ ((w >> 32) & M32)
        h = _mix(h ^ _mix(w + 0x9E3779B9))
    return h


def _uniform(seed: int, battle: int, purpose: int, counter: int, lane: int) -> float:
    hi, lo = _hash(seed, battle, purpose, counter, 2 * lane), _hash(seed, battle, purpose, counter, 2 * lane + 1)
    return (((hi >> 5) << 26) | (lo >> 6)) * 2.0**-53


SEEDS = [0, 1, 2**40 + 7, -3]
BATTLES = [0, 5, 9, 123456789]
COUNTERS = [0, 3, 7, 2**33]


def test_hash_words_matches_the_oracle_for_tensor_and_int_words():
    got = rng.hash_words(torch.tensor(SEEDS), 7, torch.tensor(2**35), torch.tensor(BATTLES))
    assert got.tolist() == [_hash(s, 7, 2**35, b) for s, b in zip(SEEDS, BATTLES, strict=True)]
    assert int(rng.hash_words(1, 2, 3)) == _hash(1, 2, 3)


@pytest.mark.parametrize("purpose", [rng.SPAWN, rng.PROGRAM, rng.EXPLORATION])
def test_uniform_matches_the_oracle(purpose):
    lanes = torch.arange(12).view(3, 4)
    u = rng.uniform(torch.tensor(SEEDS), torch.tensor(BATTLES), purpose, torch.tensor(COUNTERS), lanes, torch.float64)
    assert u.shape == (4, 3, 4)
    for b in range(4):
        for lane in range(12):
            expected = _uniform(SEEDS[b], BATTLES[b], purpose, COUNTERS[b], lane)
            assert float(u[b].flatten()[lane]) == expected
    assert 0.0 <= float(u.min()) and float(u.max()) < 1.0


def test_rows_with_own_lanes_are_the_same_numbers_as_shared_lanes():
    seed, battle, counter = torch.tensor(SEEDS), torch.tensor(BATTLES), 11
    shared = rng.uniform(seed, battle, rng.PROGRAM, counter, torch.arange(6), torch.float64)  # [B, 6]
    own = torch.tensor([[5, 0], [1, 1], [2, 4], [3, 3]])  # [B, 2] each battle's own lanes
    rows = torch.arange(4)
    per = rng.uniform(seed, battle, rng.PROGRAM, counter, own, torch.float64, rows=rows)
    assert torch.equal(per, torch.gather(shared, 1, own))
    counters = torch.tensor([11, 12, 11, 11])
    two = rng.uniform(seed, battle, rng.PROGRAM, counters, own[[3, 2]], torch.float64, rows=torch.tensor([3, 2]))
    assert torch.equal(two, per[[3, 2]])


def test_cached_stream_keys_follow_in_place_changes():
    seed, battle = torch.tensor([1, 2]), torch.tensor([5, 6])
    before = rng.uniform(seed, battle, rng.SPAWN, 0, torch.arange(3), torch.float64)
    assert torch.equal(rng.uniform(seed, battle, rng.SPAWN, 0, torch.arange(3), torch.float64), before)
    seed.add_(1)  # same object, new version: the cached key must not be used
    after = rng.uniform(seed, battle, rng.SPAWN, 0, torch.arange(3), torch.float64)
    assert after[0].tolist() == [_uniform(2, 5, rng.SPAWN, 0, lane) for lane in range(3)]
    assert not torch.equal(after, before)
