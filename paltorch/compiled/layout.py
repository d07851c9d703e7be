"""One description of the state of both engines: the torch dataclasses' fields as numpy arrays.

Every group is a ``namedtuple`` of C-contiguous numpy arrays whose names and shapes are exactly
those of the torch engine's dataclass (``ArenaState``, ``Commands``, ``TurnEvents``,
``Perception``) or program object (``PalPrograms``, ``SampleTeamPrograms``), so that numba kernels
take them as arguments (attribute access compiles to a field load) and torch sees them without
copies (``torch.from_numpy``). Per-role state of the PAL programs is role-first ``[3, B, N]``
(``ROLES`` order), so that each role's slice is a contiguous ``[B, N]`` block.

Dtypes: floats are float64 (the compiled engine is float64 only), ints int64, flags bool.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import fields

import numpy as np
import torch

from paltorch.arena.commands import Commands
from paltorch.arena.events import TurnEvents
from paltorch.arena.state import ArenaState
from paltorch.robots.perception import Perception

ROLES = ("commander", "driver", "gunner")  # == paltorch.robots.programs.ROLES; index 0, 1, 2 in [3, B, N]
COMMANDER, DRIVER, GUNNER = 0, 1, 2

ARENA_FIELDS = tuple(f.name for f in fields(ArenaState))
COMMAND_FIELDS = tuple(f.name for f in fields(Commands))
EVENT_FIELDS = tuple(f.name for f in fields(TurnEvents))
PERCEPTION_FIELDS = tuple(f.name for f in fields(Perception))

ArenaArrays = namedtuple("ArenaArrays", ARENA_FIELDS)  # ArenaState: [B, N], [B, K], [B]
CommandArrays = namedtuple("CommandArrays", COMMAND_FIELDS)  # Commands: every field [B, N]
EventArrays = namedtuple("EventArrays", EVENT_FIELDS)  # TurnEvents: [B, N], [B, K], [B, N, N], [B]
PerceptionArrays = namedtuple("PerceptionArrays", PERCEPTION_FIELDS)  # Perception: [B, N, N], [B, N]

# PalPrograms' attributes: per role [3, B, N] (ROLES order), else [B, N]
PAL_ROLE_FIELDS = ("action", "active", "elapsed", "energy_begin", "hits")
PAL_FIELDS = PAL_ROLE_FIELDS + (
    "target",
    "lock",
    "driver_idle",
    "gun_fired",
    "gun_slot",
    "gun_has_aim",
    "help_attacker",
)
PalArrays = namedtuple("PalArrays", PAL_FIELDS)

# SampleTeamPrograms' tensor attributes (the pending commands ``next`` are a CommandArrays of their own)
SAMPLE_FIELDS = (
    "leader_phase", "turning", "hit_time", "hit_bearing",  # [B, N]
    "scan_valid", "scan_x", "scan_y", "scan_order",  # [B, N, 2, N]
    "sent_x", "sent_y", "sent_order",  # [B, N, 2, N]
    "droid_phase",  # [B, N]
    "queue_x", "queue_y", "queue_time", "queue_valid",  # [B, N, Q]
    "believed_mate",  # [B, N, N] bool, whom each leader's isTeammate accepts (Lineup.believed_mate)
)  # fmt: skip
SampleArrays = namedtuple("SampleArrays", SAMPLE_FIELDS)

# The PAL robots' outputs of one turn (TurnReport, plus what BattleEnv reads); written by the kernels
REPORT_FIELDS = (
    "completed",  # [3, B, N] bool
    "terminal",  # [3, B, N] bool
    "reward",  # [3, B, N] float, Eq. 2 base reward of the completed action
    "choose",  # [3, B, N] bool
    "state_index",  # [B, N] int64 Table 2 state
    "hits_enemy",  # [B, N] int64
    "hits_teammate",  # [B, N] int64
)
ReportArrays = namedtuple("ReportArrays", REPORT_FIELDS)

_NUMPY_DTYPE = {torch.bool: np.bool_, torch.int64: np.int64}


def numpy_of(t: torch.Tensor) -> np.ndarray:
    """A C-contiguous numpy copy of a CPU tensor (floats as float64)."""
    t = t.detach().cpu()
    if t.is_floating_point():
        t = t.to(torch.float64)
    return np.ascontiguousarray(t.numpy()).copy()


def arrays_of(obj, names: tuple[str, ...], cls):
    """``cls`` of numpy copies of the tensor attributes ``names`` of a torch object."""
    return cls(*(numpy_of(getattr(obj, name)) for name in names))


def tensors_of(arrays, dataclass_type=None):
    """Torch views (no copy) of a namedtuple of arrays, as ``dataclass_type`` if given, else a dict."""
    views = {name: torch.from_numpy(a) for name, a in zip(arrays._fields, arrays, strict=True)}
    return views if dataclass_type is None else dataclass_type(**views)


def arena_arrays(state: ArenaState) -> ArenaArrays:
    """``ArenaArrays`` (numpy copies) of a torch ``ArenaState``."""
    return arrays_of(state, ARENA_FIELDS, ArenaArrays)


def command_arrays(commands: Commands) -> CommandArrays:
    """``CommandArrays`` (numpy copies) of torch ``Commands``."""
    return arrays_of(commands, COMMAND_FIELDS, CommandArrays)


def event_arrays(events: TurnEvents) -> EventArrays:
    """``EventArrays`` (numpy copies) of torch ``TurnEvents``."""
    return arrays_of(events, EVENT_FIELDS, EventArrays)


def perception_arrays(perception: Perception) -> PerceptionArrays:
    """``PerceptionArrays`` (numpy copies) of a torch ``Perception``."""
    return arrays_of(perception, PERCEPTION_FIELDS, PerceptionArrays)


def pal_arrays(programs) -> PalArrays:
    """``PalArrays`` (numpy copies) of torch ``PalPrograms`` (per-role dicts stacked role-first)."""
    out = []
    for name in PAL_FIELDS:
        value = getattr(programs, name)
        if isinstance(value, dict):
            value = torch.stack([value[r] for r in ROLES])
        out.append(numpy_of(value))
    return PalArrays(*out)


def sample_arrays(programs) -> SampleArrays:
    """``SampleArrays`` (numpy copies) of torch ``SampleTeamPrograms`` (plus its ``believed_mate``)."""
    out = []
    for name in SAMPLE_FIELDS:
        value = getattr(programs, name)
        if name == "believed_mate" and value is None:
            raise ValueError("SampleTeamPrograms.believed_mate must be set to convert it")
        out.append(numpy_of(value))
    return SampleArrays(*out)


def empty_events(b: int, n: int, k: int) -> EventArrays:
    """Preallocated ``EventArrays`` for B battles of N robots and K bullet slots (shapes of TurnEvents)."""
    nk = {"bullet_owner", "bullet_power", "bullet_heading", "bullet_x", "bullet_y", "bullet_flew", "bullet_victim",
          "bullet_damage", "bullet_hit_x", "bullet_hit_y", "bullet_hit_energy", "bullet_hit_bearing",
          "bullet_missed", "bullet_hit_bullet"}  # fmt: skip
    nn = {"scanned", "scan_bearing", "scan_distance"}
    per_battle = {"round_decided", "winner_team"}
    ints = {"fired_slot", "bullet_owner", "bullet_victim", "bullet_hit_bullet", "ram_victim", "message", "winner_team"}
    bools = {"fired", "bullet_overflow", "bullet_flew", "bullet_missed", "wall_hit", "scanned", "died", "disabled",
             "zapped", "round_decided"}  # fmt: skip
    out = []
    for name in EVENT_FIELDS:
        shape = (b, k) if name in nk else (b, n, n) if name in nn else (b,) if name in per_battle else (b, n)
        dtype = np.int64 if name in ints else np.bool_ if name in bools else np.float64
        out.append(np.zeros(shape, dtype=dtype))
    return EventArrays(*out)


def _tactics_fields() -> tuple[str, ...]:
    from paltorch.robots.tactics import Tactics

    return tuple(f.name for f in fields(Tactics))


TACTICS_FIELDS = _tactics_fields()
TacticsValues = namedtuple("TacticsValues", TACTICS_FIELDS)  # Tactics as scalars: ints int64, floats float64


def tactics_values(tactics) -> TacticsValues:
    """``Tactics`` as a namedtuple of scalars with fixed types (one compiled specialisation)."""
    values = []
    for name in TACTICS_FIELDS:
        v = getattr(tactics, name)
        values.append(np.int64(v) if name in ("commander_turns", "driver_max_turns", "idle_turns",
                                              "gunner_max_turns", "recent_turns") else np.float64(v))  # fmt: skip
    return TacticsValues(*values)
