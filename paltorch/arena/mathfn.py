"""``atan2`` and ``hypot`` whose results do not depend on the batch (DESIGN §7).

On the CPU, ATen computes ``atan2`` and ``hypot`` with SIMD (SLEEF) kernels over whole vectors and
with the C library for the elements left over at the end of each thread's chunk. The two differ in
the last bit, so an element's result depended on where it lay in the tensor, that is on the batch
size and thread count: a 1-ulp difference in a scanned position later flipped a shot, and a case
run inside ``experiment=paper`` drifted from the same case run alone. These wrappers pad the
flattened input so that every thread's chunk is a whole number of SIMD blocks: every element then
takes the vector path, whatever the batch. (Probed on torch 2.13 CPU, AVX-512: ``sin``, ``cos``,
``tan``, ``asin``, ``sqrt``, ``fmod`` and the arithmetic ops give the same bits on either path;
``atan2`` and ``hypot`` do not; ``pow`` with a tensor exponent differs across thread chunks.)
"""

from __future__ import annotations

import torch
from torch import Tensor

_SIMD_BLOCK = 32  # elements; ATen's vectorised loop steps 2 x 8 doubles (AVX-512), 32 leaves margin
_GRAIN_SIZE = 32768  # at::internal::GRAIN_SIZE: elements per thread chunk, at least


def _padded_length(n: int, threads: int) -> int:
    """Smallest length >= ``n`` whose ``parallel_for`` chunks are all whole SIMD blocks."""

    def step(m: int) -> int:  # chunks parallel_for makes of m elements, times the block
        return _SIMD_BLOCK * max(1, min(threads, -(-m // _GRAIN_SIZE)))

    m = -(-n // _SIMD_BLOCK) * _SIMD_BLOCK
    while m % step(m):
        m = -(-m // step(m)) * step(m)
    return m


def _apply(fn, *xs: Tensor) -> Tensor:
    xs = torch.broadcast_tensors(*xs)
    if xs[0].device.type != "cpu":
        return fn(*xs)
    shape = xs[0].shape
    n = xs[0].numel()
    m = _padded_length(n, torch.get_num_threads())
    flat = []
    for x in xs:
        f = x.reshape(-1)
        if m > n:
            f = torch.cat([f, f.new_zeros(m - n)])
        flat.append(f)
    return fn(*flat)[:n].view(shape)


def atan2(y: Tensor, x: Tensor) -> Tensor:
    return _apply(torch.atan2, y, x)


def hypot(x: Tensor, y: Tensor) -> Tensor:
    return _apply(torch.hypot, x, y)
