"""``ArenaConfig``: the battle's settings, validated with messages that name the key."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import torch

from paltorch.arena.constants import (
    DEFAULT_BATTLEFIELD_HEIGHT,
    DEFAULT_BATTLEFIELD_WIDTH,
    DEFAULT_GUN_COOLING_RATE,
    DEFAULT_INACTIVITY_TIME,
    MAX_BATTLEFIELD_SIZE,
    MIN_BATTLEFIELD_SIZE,
    ROBOT_KINDS,
)

_DTYPES = {"float64": torch.float64, "float32": torch.float32}
# numba: the compiled per-battle engine (paltorch.compiled, CPU, float64); torch: this batched tensor
# engine (the reference, and the one for CUDA); pymunk: the torch engine with pymunk's geometry.
BACKENDS = ("numba", "torch", "pymunk")


def _paper_teams() -> list[int | None]:
    return [0] * 5 + [1] * 5


@dataclass
class ArenaConfig:
    """Settings of B identical battles (the paper's: two teams of five on 800 x 600).

    Attributes:
        num_battles: B, battles advanced together.
        width, height: field size in px, integers in [400, 5000] (spec §1.1).
        teams: team of each robot (N entries); ``None`` = a robot without team. The first member
            of a team is its leader (+100 energy, spec §12.1).
        kinds: kind of each robot: ``"advanced"`` (AdvancedRobot / TeamRobot) or ``"droid"``
            (TeamRobot + robocode.Droid: +20 energy, no radar). Default all ``"advanced"``.
        gun_cooling_rate: heat/turn, > 0 (Robocode default 0.1).
        inactivity_time: turns without 10 energy of activity before the zap, >= 0 (default 450).
        round_tail_turns: turns run after the decisive turn (Robocode: 150; DESIGN [A] default 0).
        bullets_per_robot: bullet slots per robot; None = a bound that cannot overflow.
        dtype: ``"float64"`` (trace-exact) or ``"float32"`` (faster, not trace-exact).
        device: torch device.
        seed: seed of the battles' random streams.
        backend: ``"torch"`` (this batched engine), ``"numba"`` (the compiled engine,
            ``paltorch.compiled``; ``Arena.step`` then copies the state in and out, a convenience:
            ``paltorch.compiled.engine`` steps its own buffers in place) or ``"pymunk"`` (the torch
            engine with the pymunk reference geometry, ``paltorch.arena.pymunk_backend``; slow).
    """

    num_battles: int = 1
    width: int = DEFAULT_BATTLEFIELD_WIDTH
    height: int = DEFAULT_BATTLEFIELD_HEIGHT
    teams: Sequence[int | None] = field(default_factory=_paper_teams)
    kinds: Sequence[str] | None = None
    gun_cooling_rate: float = DEFAULT_GUN_COOLING_RATE
    inactivity_time: int = DEFAULT_INACTIVITY_TIME
    round_tail_turns: int = 0
    bullets_per_robot: int | None = None
    dtype: str = "float64"
    device: str = "cpu"
    seed: int = 0
    backend: str = "torch"

    def __post_init__(self) -> None:
        check_field_size("width", self.width)
        check_field_size("height", self.height)
        if int(self.num_battles) < 1:
            raise ValueError(f"arena.num_battles must be >= 1, got {self.num_battles}")
        if len(self.teams) < 1:
            raise ValueError("arena.teams must list at least one robot")
        if self.kinds is not None:
            if len(self.kinds) != len(self.teams):
                raise ValueError(
                    f"arena.kinds must have one entry per robot ({len(self.teams)}), got {len(self.kinds)}"
                )
            for i, kind in enumerate(self.kinds):
                check_robot_kind(f"arena.kinds[{i}]", kind)
        if not self.gun_cooling_rate > 0:
            raise ValueError(f"arena.gun_cooling_rate must be > 0, got {self.gun_cooling_rate}")
        if int(self.inactivity_time) < 0:
            raise ValueError(f"arena.inactivity_time must be >= 0, got {self.inactivity_time}")
        if int(self.round_tail_turns) < 0:
            raise ValueError(f"arena.round_tail_turns must be >= 0, got {self.round_tail_turns}")
        if self.bullets_per_robot is not None and int(self.bullets_per_robot) < 1:
            raise ValueError(f"arena.bullets_per_robot must be >= 1 or None, got {self.bullets_per_robot}")
        if self.dtype not in _DTYPES:
            raise ValueError(f"arena.dtype must be one of {sorted(_DTYPES)}, got {self.dtype!r}")
        check_backend(self.backend)
        check_engine(self.backend, self.device, self.dtype)

    @property
    def torch_dtype(self) -> torch.dtype:
        return _DTYPES[self.dtype]

    @property
    def num_robots(self) -> int:
        return len(self.teams)


def check_field_size(key: str, value: float) -> None:
    """Raises ``ValueError`` unless ``value`` is an integer in [400, 5000] (spec §1.1)."""
    if (
        isinstance(value, bool)
        or not float(value).is_integer()
        or not (MIN_BATTLEFIELD_SIZE <= value <= MAX_BATTLEFIELD_SIZE)
    ):
        raise ValueError(
            f"arena.{key} must be an integer in [{MIN_BATTLEFIELD_SIZE}, {MAX_BATTLEFIELD_SIZE}] px, got {value!r}"
        )


def check_robot_kind(key: str, kind: str) -> None:
    """Raises ``ValueError`` for a robot kind other than those in ``ROBOT_KINDS``."""
    if kind not in ROBOT_KINDS:
        raise ValueError(f"{key} must be one of {list(ROBOT_KINDS)}, got {kind!r}")


def check_backend(backend: str) -> None:
    """Raises ``ValueError`` for a geometry backend other than those in ``BACKENDS``."""
    if backend not in BACKENDS:
        raise ValueError(f"arena.backend must be one of {list(BACKENDS)}, got {backend!r}")


def default_backend(device: str) -> str:
    """The engine a device gets when none is named: ``numba`` on the CPU, ``torch`` elsewhere."""
    return "numba" if str(device).split(":")[0] == "cpu" else "torch"


def check_engine(backend: str, device: str, dtype: str) -> None:
    """Raises ``ValueError`` (one line naming the key) for a device torch lacks or a backend that cannot
    run on it: numba runs on the CPU in float64 only."""
    try:
        kind = torch.device(device).type
    except (RuntimeError, TypeError):
        raise ValueError(f"arena.device must be a torch device such as 'cpu' or 'cuda', got {device!r}") from None
    if kind == "cuda" and not torch.cuda.is_available():
        raise ValueError(
            f"arena.device={device!r} but this torch has no CUDA (torch.cuda.is_available() is False); "
            "use arena.device=cpu"
        )
    if backend == "numba" and kind != "cpu":
        raise ValueError(f"arena.backend=numba runs on the CPU only; arena.device={device!r} needs arena.backend=torch")
    if backend == "numba" and dtype != "float64":
        raise ValueError(f"arena.backend=numba computes in float64 only; arena.dtype={dtype!r} needs arena.backend=torch")
