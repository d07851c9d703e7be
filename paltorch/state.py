"""A run's state as plain data: every tensor, array and scalar of its objects, by path, and back.

A checkpoint must not be a pickle (opening a run folder received from someone else must not run
code). ``state_of(objects)`` walks a run's objects (the env, the policy, the learner, the
recorder) and returns ``{path: tensor}`` and ``{path: scalar}``; ``load_state(objects, ...)``
walks freshly built objects of the same config and copies the saved values into them, in place (so
that every view of a tensor, such as the compiled engine's numpy views, sees them). Both are plain
data for ``torch.load(..., weights_only=True)``.

The walk enters containers (dicts, lists, tuples and namedtuples), paltorch's own objects (its
dataclasses included), and torch modules through their parameters, buffers and submodules; its leaves are
tensors, numpy arrays and scalars (int, float, bool, str, None). Library objects (TorchRL specs,
devices, dtypes) are not entered: they follow from the config. A path names attributes, keys and
indices joined by ``/``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
import torch
from torch import Tensor

SCALARS = (bool, int, float, str, type(None))


class StateMismatch(ValueError):
    """Saved state that does not fit the objects it is loaded into (another config, or a damaged file)."""


def _enters(obj) -> bool:
    """paltorch's own objects (its dataclasses included); a library's are left alone."""
    return type(obj).__module__.startswith("paltorch")


def _children(obj) -> Iterator[tuple[str, Any]]:
    """(name, child) of an object the walk enters; nothing for a leaf or a library object."""
    if isinstance(obj, dict):
        for key, value in obj.items():
            if isinstance(key, str):
                yield key, value
    elif isinstance(obj, (list, tuple)):
        yield from ((str(i), value) for i, value in enumerate(obj))
    elif isinstance(obj, torch.nn.Module):
        for group in ("_parameters", "_buffers", "_modules"):
            yield from ((f"{group}.{k}", v) for k, v in getattr(obj, group).items() if v is not None)
        if _enters(obj):
            skip = {"_parameters", "_buffers", "_modules"}
            yield from ((k, v) for k, v in vars(obj).items() if k not in skip and not k.startswith("__"))
    elif _enters(obj) and dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        yield from ((f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj))
    elif _enters(obj) and hasattr(obj, "__dict__"):
        yield from vars(obj).items()


def _is_leaf(obj) -> bool:
    return isinstance(obj, (Tensor, np.ndarray, np.generic, *SCALARS))


def _walk(obj, path: str, seen: set[int]) -> Iterator[tuple[str, Any, Any, Any]]:
    """(path, leaf, parent, name) of every leaf below ``obj``; each object is entered once."""
    if _is_leaf(obj):
        yield path, obj, None, None
        return
    if id(obj) in seen:
        return
    seen.add(id(obj))
    for name, child in _children(obj):
        sub = f"{path}/{name}" if path else name
        if _is_leaf(child):
            yield sub, child, obj, name
        else:
            yield from _walk(child, sub, seen)


def state_of(objects: dict[str, Any]) -> tuple[dict[str, Tensor], dict[str, Any]]:
    """The tensors (numpy arrays as tensors, copied) and scalars of ``objects``, by path."""
    tensors, values = {}, {}
    seen: set[int] = set()
    for root, obj in objects.items():
        for path, leaf, _, _ in _walk(obj, root, seen):
            if isinstance(leaf, Tensor):
                tensors[path] = leaf.detach().cpu().clone()
            elif isinstance(leaf, np.ndarray):
                tensors[path] = torch.from_numpy(np.array(leaf, copy=True))
            elif isinstance(leaf, np.generic):
                values[path] = leaf.item()
            else:
                values[path] = leaf
    return tensors, values


def load_state(
    objects: dict[str, Any], tensors: dict[str, Tensor], values: dict[str, Any], strict: bool = True
) -> None:
    """Copies saved ``tensors`` and ``values`` into ``objects`` (built like the saved ones), in place.

    Raises:
        StateMismatch: a path of the objects is missing from the saved state or has another shape
            or dtype (another config, or a damaged file); or (``strict``) the saved state has paths
            the objects lack.
    """
    used = set()
    seen: set[int] = set()
    for root, obj in objects.items():
        for path, leaf, parent, name in _walk(obj, root, seen):
            used.add(path)
            if isinstance(leaf, (Tensor, np.ndarray)):
                saved = tensors.get(path)
                if saved is None:
                    raise StateMismatch(f"no saved value for {path}")
                if tuple(saved.shape) != tuple(leaf.shape):
                    raise StateMismatch(f"{path} has shape {tuple(saved.shape)}, expected {tuple(leaf.shape)}")
                if isinstance(leaf, Tensor):
                    if saved.dtype != leaf.dtype:
                        raise StateMismatch(f"{path} has dtype {saved.dtype}, expected {leaf.dtype}")
                    with torch.no_grad():
                        leaf.copy_(saved)
                else:
                    if saved.numpy().dtype != leaf.dtype:
                        raise StateMismatch(f"{path} has dtype {saved.numpy().dtype}, expected {leaf.dtype}")
                    leaf[...] = saved.numpy()
                continue
            if path not in values:
                raise StateMismatch(f"no saved value for {path}")
            value = values[path]
            current = leaf.item() if isinstance(leaf, np.generic) else leaf
            if value == current:
                continue
            if isinstance(parent, tuple) or parent is None:  # a constant of the config (namedtuples are immutable)
                raise StateMismatch(f"{path} is {value!r} in the checkpoint, {current!r} now")
            if isinstance(parent, list):
                parent[int(name)] = value
            elif isinstance(parent, dict):
                parent[name] = value
            else:
                setattr(parent, name, value)
    extra = (set(tensors) | set(values)) - used
    if strict and extra:
        raise StateMismatch(f"the checkpoint holds {len(extra)} values these objects lack, e.g. {sorted(extra)[0]}")
