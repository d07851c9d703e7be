"""Agent models as data: personality specs, per-robot team compositions and information models.

A **personality spec** says which preference vector ``A = (A_S, A_N, A_T, A_F)`` (Eq. 3) agents of
one role get. It is one of:

- a name from a catalog: the paper's five (``PERSONALITIES``) and the user's own
  (``conf/personality/<name>.yaml``);
- a vector of four non-negative numbers, e.g. ``[0, 1.5, 0, 1]``;
- for the robots of one team, a list of ``R`` such entries, one per robot (robot 0 is the leader).

An **information model** (``tallies``) gives every action of every role its S/N/T/F activations,
the Tables 3-5 of the paper by default (``TALLIES``): one row of four non-negative numbers per action.

A spec's **label** names it in case folders and ``case.json``: the name; ``A0_1.5_0_1`` for a
vector; for a per-robot list the robots' labels joined by ``.`` with repeats counted
(``FN.TSx4``), or one label when every robot has the same. These functions are plain Python; errors
are ``ModelError`` with one line naming the key and what is allowed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence

from paltorch.pal.personality import FUNCTIONS, PERSONALITIES, ROLES, TALLIES

NAME_PATTERN = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")  # a personality name: it becomes part of folder names
NUM_ACTIONS = {role: len(rows) for role, rows in TALLIES.items()}  # actions of each role (Tables 3-5)

Vector = tuple[float, float, float, float]


class ModelError(ValueError):
    """A bad agent model (personality, team composition or tallies); the message is one line."""


def _is_number(x) -> bool:
    return not isinstance(x, bool) and isinstance(x, (int, float))


def _is_sequence(x) -> bool:
    return isinstance(x, Sequence) and not isinstance(x, str)


def is_vector(value) -> bool:
    """Whether ``value`` is a sequence of numbers (a preference vector, valid or not)."""
    return _is_sequence(value) and len(value) > 0 and all(_is_number(x) for x in value)


def check_vector(key: str, value) -> Vector:
    """``value`` as a preference vector: four finite numbers >= 0 (``A_S, A_N, A_T, A_F``)."""
    if not is_vector(value) or len(value) != len(FUNCTIONS):
        raise ModelError(f"{key} must be a vector of {len(FUNCTIONS)} numbers (A_S, A_N, A_T, A_F), got {value!r}")
    if not all(math.isfinite(x) and x >= 0 for x in value):
        raise ModelError(f"{key} must have entries >= 0 (A_S, A_N, A_T, A_F), got {list(value)!r}")
    return tuple(float(x) for x in value)  # type: ignore[return-value]


def check_catalog(key: str, catalog: Mapping[str, Sequence[float]]) -> dict[str, Vector]:
    """The named personalities, each name a word (it becomes part of folder names) with a vector."""
    out = {}
    for name, vector in catalog.items():
        if not isinstance(name, str) or not NAME_PATTERN.match(name):
            raise ModelError(f"{key}: a personality name must be a word of letters, digits and _, got {name!r}")
        out[name] = check_vector(f"{key}.{name}", vector)
    return out


def paper_catalog() -> dict[str, Vector]:
    """The paper's five personalities (``paper/pal2014.yaml``)."""
    return {name: tuple(float(x) for x in a) for name, a in PERSONALITIES.items()}  # type: ignore[misc]


def check_tallies(
    key: str, tallies: Mapping[str, Sequence[Sequence[float]]]
) -> dict[str, tuple[tuple[float, ...], ...]]:
    """An information model: role -> one row ``[S, N, T, F]`` of numbers >= 0 per action of the role."""
    if not isinstance(tallies, Mapping):
        raise ModelError(f"{key} must map each of {list(ROLES)} to its rows, got {tallies!r}")
    unknown = sorted(set(tallies) - set(ROLES))
    missing = [role for role in ROLES if role not in tallies]
    if unknown or missing:
        raise ModelError(f"{key} must have the roles {list(ROLES)}, got {sorted(tallies)}")
    out = {}
    for role in ROLES:
        rows, n = tallies[role], NUM_ACTIONS[role]
        if not _is_sequence(rows) or len(rows) != n or not all(is_vector(r) and len(r) == 4 for r in rows):
            raise ModelError(
                f"{key}.{role} must be {n} rows (one per action) of 4 numbers [S, N, T, F], got {plain(rows)!r}"
            )
        if not all(math.isfinite(x) and x >= 0 for r in rows for x in r):
            raise ModelError(f"{key}.{role} must have entries >= 0, got {plain(rows)!r}")
        out[role] = tuple(tuple(float(x) for x in r) for r in rows)
    return out


def plain(value):
    """Lists for any sequence (tuples, OmegaConf lists), recursively: a spec as a config file spells it."""
    if _is_sequence(value):
        return [plain(v) for v in value]
    return value


def _number_label(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else repr(float(x))


def entry_label(entry) -> str:
    """The label of one robot's personality: its name, or ``A`` + the vector (``A0_1.5_0_1``)."""
    if isinstance(entry, str):
        return entry
    return "A" + "_".join(_number_label(x) for x in entry)


def spec_label(spec) -> str:
    """The label of a spec (see the module docstring): ``FN``, ``A0_1.5_0_1``, ``FN.TSx4``."""
    if isinstance(spec, str) or is_vector(spec):
        return entry_label(spec)
    labels = [entry_label(e) for e in spec]
    if len(set(labels)) == 1:
        return labels[0]
    runs: list[list] = []
    for label in labels:
        if runs and runs[-1][0] == label:
            runs[-1][1] += 1
        else:
            runs.append([label, 1])
    return ".".join(label if k == 1 else f"{label}x{k}" for label, k in runs)


def robot_labels(spec, robots: int) -> list[str]:
    """One label per robot of a (valid) spec."""
    if isinstance(spec, str) or is_vector(spec):
        return [entry_label(spec)] * robots
    return [entry_label(e) for e in spec]


def _allowed(catalog: Mapping[str, Vector], robots: int) -> str:
    return f"a personality ({', '.join(catalog)}), a vector [A_S, A_N, A_T, A_F] of numbers >= 0, or a list of {robots} of these (one per robot)"


def _entry(key: str, entry, catalog: Mapping[str, Vector], robots: int) -> Vector:
    if isinstance(entry, str):
        if entry not in catalog:
            raise ModelError(f"{key} must be {_allowed(catalog, robots)}; got {entry!r}")
        return catalog[entry]
    if is_vector(entry):
        return check_vector(key, entry)
    raise ModelError(f"{key} must be {_allowed(catalog, robots)}; got {plain(entry)!r}")


def resolve_spec(key: str, spec, robots: int, catalog: Mapping[str, Vector] | None = None) -> tuple[Vector, ...]:
    """The ``R`` preference vectors of one role of one team (robot 0 first); ``ModelError`` naming ``key``."""
    catalog = paper_catalog() if catalog is None else catalog
    if isinstance(spec, str) or is_vector(spec):
        return (_entry(key, spec, catalog, robots),) * robots
    if not _is_sequence(spec):
        raise ModelError(f"{key} must be {_allowed(catalog, robots)}; got {spec!r}")
    if len(spec) != robots:
        raise ModelError(
            f"{key} must list one personality per robot of the team ({robots}), got {len(spec)}: {plain(spec)!r}"
        )
    return tuple(_entry(f"{key}[{i}]", e, catalog, robots) for i, e in enumerate(spec))


def role_spec(name: str, vector, robots, catalog: Mapping[str, Vector]):
    """The spec of a role node (``conf/commander`` etc.): ``robots`` when given; else the vector ``A``,
    labelled by ``name`` when ``name`` is the catalog's personality of that vector; else ``name``."""
    if robots is not None:
        return [e if isinstance(e, str) else list(e) for e in robots]
    if vector is not None:
        if name in catalog and is_vector(vector) and tuple(float(x) for x in vector) == catalog[name]:
            return name
        return list(vector)
    return name
