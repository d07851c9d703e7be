"""Checks the command line of ``scripts/train.py`` before Hydra sees it, for one-line errors.

Hydra reports an unknown group option over several lines and an unknown key with a hint about
``+key``; these checks say in one line which key is wrong and what is allowed. They read the
``conf/`` folder and the schema only; hydra is not imported.
"""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

from paltorch.config import TrainConfig

GROUPS = ("arena", "commander", "driver", "gunner", "opponent", "learner", "tactics", "experiment", "logger",
          "case", "debug", "sweep", "tallies")  # fmt: skip


ROLE_GROUPS = ("commander", "driver", "gunner")  # each also offers every conf/personality file (config_store)


def group_options(conf_dir: Path, group: str) -> list[str]:
    """The option names of a config group (its yaml files; a role group's include the personalities')."""
    names = {p.stem for p in (Path(conf_dir) / group).glob("*.yaml")}
    if group in ROLE_GROUPS:
        names |= {p.stem for p in (Path(conf_dir) / "personality").glob("*.yaml")}
    return sorted(names)


def _nested_keys(cls: type, prefix: str = "") -> dict[str, str]:
    """leaf name -> full dotted key, for suggestions (first match wins)."""
    out: dict[str, str] = {}
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            for leaf, full in _nested_keys(kind, f"{prefix}{f.name}.").items():
                out.setdefault(leaf, full)
        else:
            out.setdefault(f.name, prefix + f.name)
    return out


def check_overrides(argv: list[str], conf_dir: Path, schema: type = TrainConfig, groups: tuple = GROUPS) -> str | None:
    """The first problem with the group choices / top-level keys in ``argv``, or None (``schema``:
    the app's config class; ``groups``: its config groups)."""
    top = {f.name for f in dataclasses.fields(schema)}
    leaves = _nested_keys(schema)
    for arg in argv:
        if arg.startswith("-") or "=" not in arg:
            continue
        key, value = arg.split("=", 1)
        key = key.lstrip("+~")
        if key.startswith("hydra") or "/" in key:
            continue
        if key in groups:
            options = group_options(conf_dir, key)
            if value.startswith(("glob(", "range(", "choice(", "interval(", "sort(", "shuffle(")) or value == "null":
                continue
            for choice in value.split(","):
                if choice not in options:
                    return f"{key}={choice}: allowed values are {', '.join(options)}"
        elif "." not in key and key not in top:
            hint = f"; did you mean {leaves[key]}?" if key in leaves else ""
            allowed = ", ".join(sorted(top | set(groups)))
            return f"{key} is not a config key{hint} (top-level keys and groups: {allowed})"
    return None
