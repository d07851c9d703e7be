"""The search space of a study: config keys, each a categorical choice or a numeric range.

``tune.space`` maps keys to domains, nested or dotted (``{tactics: {fire_power: ...}}`` is
``tactics.fire_power``). A domain is a list (a categorical choice of its values) or a mapping
``{low, high[, step][, log]}`` (a float, or an int where the key is an integer). The keys:

- ``commander`` / ``driver`` / ``gunner``: a list of catalog personalities for the whole role of the
  PAL team (one Optuna parameter);
- ``<role>.robots``: a list of personalities, chosen per robot (``R`` parameters ``<role>.robots[k]``,
  robot 0 the leader): heterogeneous teams;
- ``<role>.A``: a range: the preference vector, each of its 4 entries in the range (``<role>.A[i]``);
- ``opponent.<role>`` with the same suffixes: the learning opponent's team;
- ``tactics.<key>``: the [A] robot parameters (``paltorch.robots.tactics.Tactics``);
- ``learner.<alpha|gamma|epsilon|reward_adjustment>``.

A trial's values give every base case its team specs (``team`` keys, batched: the trials of one
batch are cases of one run) and the run's tactics and learner (``global`` keys: trials that differ
there play in runs of their own, since the engine has one tactics and one learner per run).
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Any

from paltorch.config import ConfigError, LearnerSettings, TrainConfig
from paltorch.pal.models import plain
from paltorch.pal.personality import ADJUSTMENTS, FUNCTIONS, ROLES
from paltorch.robots.tactics import Tactics

TEAM_PREFIXES = {"": 0, "opponent.": 1}  # key prefix -> team
ROLE_SUFFIXES = ("", ".robots", ".A")  # a whole role, one choice per robot, a preference vector
RANGE_KEYS = {"low", "high", "step", "log"}


@dataclass(frozen=True)
class Param:
    """One Optuna parameter: ``name`` (``commander.robots[2]``) of config ``key`` (``commander.robots``),
    entry ``index`` of a per-robot list or a vector; a categorical ``choices`` or a range."""

    name: str
    key: str
    index: int | None = None
    choices: tuple | None = None
    low: float | None = None
    high: float | None = None
    step: float | None = None
    log: bool = False
    integer: bool = False

    @property
    def team(self) -> int | None:
        """0 or 1 for a team key (a personality), None for a global one (tactics, learner)."""
        if self.key.startswith(("tactics.", "learner.")):
            return None
        return 1 if self.key.startswith("opponent.") else 0

    @property
    def role(self) -> str | None:
        return None if self.team is None else self.key.removeprefix("opponent.").split(".")[0]

    def suggest(self, trial) -> Any:
        """The trial's value (Optuna's ``suggest_*``)."""
        if self.choices is not None:
            return trial.suggest_categorical(self.name, list(self.choices))
        if self.integer:
            return trial.suggest_int(self.name, int(self.low), int(self.high), step=int(self.step or 1), log=self.log)
        return trial.suggest_float(self.name, self.low, self.high, step=self.step, log=self.log)


def _allowed_keys(robots: int) -> str:
    tactics = [f.name for f in dataclasses.fields(Tactics)]
    learner = [f.name for f in dataclasses.fields(LearnerSettings)]
    return (
        f"allowed: {', '.join(ROLES)} (with .robots for one choice per robot of {robots}, or .A for a vector range), "
        f"the same under opponent. (opponent=learning), tactics.<{'|'.join(tactics)}>, learner.<{'|'.join(learner)}>"
    )


def flatten(space, prefix: str = "") -> dict[str, Any]:
    """``{a: {b: domain}}`` -> ``{"a.b": domain}``; a mapping with ``low`` / ``high`` is a domain."""
    out = {}
    for key, value in (space or {}).items():
        full = f"{prefix}{key}"
        if isinstance(value, dict) and not (set(value) & {"low", "high"}):
            out.update(flatten(value, f"{full}."))
        else:
            out[full] = plain(value) if not isinstance(value, dict) else dict(value)
    return out


def _range(key: str, domain: dict, integer: bool) -> dict:
    unknown = sorted(set(domain) - RANGE_KEYS)
    if unknown or not {"low", "high"} <= set(domain):
        raise ConfigError(f"tune.space.{key}: a range is {{low, high[, step][, log]}}, got {domain!r}")
    low, high, step, log = domain["low"], domain["high"], domain.get("step"), bool(domain.get("log", False))
    for name, x in (("low", low), ("high", high)) + ((("step", step),) if step is not None else ()):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ConfigError(f"tune.space.{key}.{name} must be a number, got {x!r}")
    if low > high:
        raise ConfigError(f"tune.space.{key}: low ({low}) must be <= high ({high})")
    if step is not None and step <= 0:
        raise ConfigError(f"tune.space.{key}.step must be > 0, got {step!r}")
    if log and (low <= 0 or step is not None):
        raise ConfigError(f"tune.space.{key}: log needs low > 0 and no step, got {domain!r}")
    if integer and not all(float(x).is_integer() for x in (low, high, step or 1)):
        raise ConfigError(f"tune.space.{key} is an integer key: low, high and step must be integers, got {domain!r}")
    return {"low": low, "high": high, "step": step, "log": log, "integer": integer}


def _choices(key: str, domain) -> tuple:
    if not isinstance(domain, list) or not domain:
        raise ConfigError(
            f"tune.space.{key} must be a non-empty list of choices or a range {{low, high}}, got {domain!r}"
        )
    if not all(isinstance(x, (str, int, float, bool)) for x in domain):
        raise ConfigError(f"tune.space.{key}: choices must be names or numbers, got {domain!r}")
    if len(set(domain)) != len(domain):
        raise ConfigError(f"tune.space.{key} repeats a choice: {domain!r}")
    return tuple(domain)


def _team_params(key: str, domain, robots: int, catalog) -> list[Param]:
    rest = key.removeprefix("opponent.")
    role, _, suffix = rest.partition(".")
    if suffix == "A":
        if not isinstance(domain, dict):
            raise ConfigError(
                f"tune.space.{key} must be a range {{low, high[, step]}} of the vector's entries, got {domain!r}"
            )
        r = _range(key, domain, integer=False)
        if r["low"] < 0:
            raise ConfigError(f"tune.space.{key}.low must be >= 0 (a preference vector's entries are >= 0)")
        return [Param(f"{key}[{i}]", key, i, **r) for i in range(len(FUNCTIONS))]
    choices = _choices(key, domain)
    bad = [c for c in choices if c not in catalog]
    if bad:
        raise ConfigError(f"tune.space.{key}: {bad[0]!r} is not a personality; allowed: {', '.join(catalog)}")
    if suffix == "robots":
        return [Param(f"{key}[{k}]", key, k, choices) for k in range(robots)]
    return [Param(key, key, None, choices)]


def _global_params(key: str, domain) -> list[Param]:
    group, _, name = key.partition(".")
    hints = typing.get_type_hints(Tactics if group == "tactics" else LearnerSettings)
    integer = hints[name] is int
    if isinstance(domain, dict):
        if key == "learner.reward_adjustment":
            raise ConfigError(f"tune.space.{key} is categorical: give a list of {list(ADJUSTMENTS)}")
        r = _range(key, domain, integer)
        params = [Param(key, key, **r)]
        probes = [r["low"], r["high"]]
    else:
        choices = _choices(key, domain)
        params = [Param(key, key, None, choices)]
        probes = list(choices)
    for value in probes:  # every end of the domain must be a valid value of the key
        check_global(key, value)
    return params


def check_global(key: str, value) -> None:
    """``ConfigError`` unless ``value`` is valid for the tactics or learner key ``key``."""
    group, _, name = key.partition(".")
    if group == "tactics":
        try:
            Tactics.from_dict({name: value})
        except ValueError as exc:
            raise ConfigError(f"tune.space.{key}: {exc}") from None
    elif name == "reward_adjustment":
        if value not in ADJUSTMENTS:
            raise ConfigError(f"tune.space.{key}: {value!r} is not one of {list(ADJUSTMENTS)}")
    elif isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 1:
        raise ConfigError(f"tune.space.{key}: {value!r} is not a number in [0, 1]")


def _is_team_key(key: str) -> bool:
    rest = key.removeprefix("opponent.")
    role, _, suffix = rest.partition(".")
    return role in ROLES and ("." + suffix if suffix else "") in ROLE_SUFFIXES


def _is_global_key(key: str) -> bool:
    group, _, name = key.partition(".")
    if group == "tactics":
        return name in {f.name for f in dataclasses.fields(Tactics)}
    return group == "learner" and name in {f.name for f in dataclasses.fields(LearnerSettings)}


def parse_space(space, cfg: TrainConfig) -> list[Param]:
    """The Optuna parameters of ``tune.space`` for the base config ``cfg``; ``ConfigError`` names the key."""
    flat = flatten(space)
    if not flat:
        raise ConfigError(
            "tune.space is empty: give at least one key to search, e.g. tune=roles or +tune.space.commander=[TS,FN]; "
            + _allowed_keys(cfg.arena.robots_per_team)
        )
    catalog, robots = cfg.catalog(), cfg.arena.robots_per_team
    params: list[Param] = []
    roles_seen: dict[tuple[int, str], str] = {}
    for key, domain in flat.items():
        if _is_team_key(key):
            team = 1 if key.startswith("opponent.") else 0
            role = key.removeprefix("opponent.").split(".")[0]
            if (team, role) in roles_seen:
                raise ConfigError(f"tune.space.{key}: {roles_seen[team, role]} already searches this role; keep one")
            roles_seen[team, role] = key
            if cfg.experiment.cases or cfg.experiment.teams:
                raise ConfigError(
                    f"tune.space.{key}: a personality search starts from one case (experiment=single), but "
                    f"experiment={cfg.experiment.name} sets its own cases; search tactics.* / learner.* there"
                )
            if team == 1 and cfg.opponent.name != "learning":
                raise ConfigError(
                    f"tune.space.{key}: the static opponent (MyFirstTeam) has no agents; use opponent=learning"
                )
            params += _team_params(key, domain, robots, catalog)
        elif _is_global_key(key):
            params += _global_params(key, domain)
        else:
            raise ConfigError(f"tune.space: unknown key {key!r}; {_allowed_keys(robots)}")
    return params


def assemble(params: list[Param], values: dict[str, Any]) -> tuple[dict[tuple[int, str], Any], dict[str, Any]]:
    """A trial's ``values`` (Optuna parameter name -> value) as team specs ``{(team, role): spec}`` and
    global values ``{"tactics.fire_power": 2.0, ...}``."""
    specs: dict[tuple[int, str], Any] = {}
    globals_: dict[str, Any] = {}
    for p in params:
        v = values[p.name]
        if p.team is None:
            globals_[p.key] = v
        elif p.index is None:
            specs[p.team, p.role] = v
        else:
            n = len(FUNCTIONS) if p.key.endswith(".A") else None
            entry = specs.setdefault((p.team, p.role), [None] * (n or 0))
            if n is None and len(entry) <= p.index:
                entry.extend([None] * (p.index + 1 - len(entry)))
            entry[p.index] = v
    return specs, globals_


def overrides_of(params: list[Param], values: dict[str, Any]) -> list[str]:
    """``scripts/train.py`` overrides that set ``values``: ``commander=FN``, ``commander.robots=[FN,TS,...]``,
    ``commander.A=[0.5,1,0,2]``, ``opponent.driver=TS``, ``tactics.fire_power=2.0``."""
    specs, globals_ = assemble(params, values)
    out = []
    for (team, role), spec in specs.items():
        key = f"{'opponent.' if team else ''}{role}"
        kind = next(p.key for p in params if p.team == team and p.role == role)
        if isinstance(spec, list):
            text = "[" + ",".join(_text(x) for x in spec) + "]"
            out.append(f"{key}.robots={text}" if kind.endswith(".robots") and team == 0 else
                       f"{key}.A={text}" if team == 0 else f"{key}={text}")  # fmt: skip
        else:
            out.append(f"{key}={spec}")
    out += [f"{key}={_text(v)}" for key, v in globals_.items()]
    return out


def _text(x) -> str:
    return repr(float(x)) if isinstance(x, float) else str(x)
