"""Flat indexing for the candidate lists of the pair tests: one index into a flattened view.

Gathering ``t[b, i, j]`` with three index tensors costs about 8x ``index_select`` on the flat view
(54,000 candidates on this project's 2-core CPU: 236 vs 30 us), and ``index_put_`` about 3x
``index_copy``; the numbers are the same. Flat indices are row-major, as ``nonzero`` lists them.
"""

from __future__ import annotations

import torch
from torch import Tensor


def nonzero(mask: Tensor) -> Tensor:
    """``[P]`` int64 flat (row-major) indices of the True entries of ``mask``."""
    return mask.reshape(-1).nonzero()[:, 0]


def take(values: Tensor, index: Tensor) -> Tensor:
    """``[P]`` entries of ``values`` (any shape) at the flat indices ``index [P]``."""
    return values.reshape(-1).index_select(0, index)


def put(values: Tensor, index: Tensor, new: Tensor) -> Tensor:
    """A copy of ``values`` with ``new [P]`` written at the distinct flat indices ``index [P]``."""
    return values.reshape(-1).index_copy(0, index, new.to(values.dtype)).view(values.shape)


def rows(index: Tensor, row_length: int) -> Tensor:
    """``[P]`` flat index of the row (all dims but the last) of each flat index."""
    return torch.div(index, row_length, rounding_mode="floor")
