"""Building an arena and stepping it: ``new_state`` (any per-battle settings) and ``Arena``."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor

from paltorch.arena.commands import Commands
from paltorch.arena.config import ArenaConfig, check_backend, check_field_size, check_robot_kind
from paltorch.arena.constants import MAX_TURN_RATE_RADIANS, MAX_VELOCITY, STATE_DEAD
from paltorch.arena.events import TurnEvents
from paltorch.arena.spawn import start_round
from paltorch.arena.state import ArenaState, bullet_slots_needed
from paltorch.arena.step import TORCH_GEOMETRY, Geometry, step


def make_geometry(backend: str = "torch") -> Geometry:
    """The ``Geometry`` of the torch engine for a backend: ``"torch"`` (batched) or ``"pymunk"`` (the
    reference, one space per battle); ``"numba"`` runs no torch geometry (the batched one is returned)."""
    check_backend(backend)
    if backend in ("torch", "numba"):
        return TORCH_GEOMETRY
    from paltorch.arena.pymunk_backend import PymunkGeometry

    return PymunkGeometry().as_geometry()


def team_layout(teams: Sequence[int | None]) -> tuple[list[int], list[bool]]:
    """Team ids in ``[0, N)`` and leader flags from a per-robot team list (None = no team)."""
    ids: dict[int, int] = {}
    team, leader = [], []
    for i, t in enumerate(teams):
        if t is None:
            team.append(i)
            leader.append(False)
        elif t in ids:
            team.append(ids[t])
            leader.append(False)
        else:
            ids[t] = i
            team.append(i)
            leader.append(True)
    return team, leader


def new_state(
    *,
    width: Tensor,
    height: Tensor,
    team: Tensor,
    is_leader: Tensor,
    is_droid: Tensor,
    present: Tensor,
    gun_cooling_rate: Tensor,
    inactivity_time: Tensor,
    round_tail_turns: Tensor,
    seed: Tensor,
    battle_id: Tensor,
    bullets_per_robot: int | None = None,
    dtype: torch.dtype = torch.float64,
    positions: Tensor | None = None,
) -> ArenaState:
    """A started arena (round 0, t = 0) with per-battle settings.

    Per battle: ``width``, ``height``, ``gun_cooling_rate`` ``[B]`` float; ``inactivity_time``,
    ``round_tail_turns``, ``seed``, ``battle_id`` ``[B]`` int64. Per robot: ``team`` ``[B, N]`` int64
    ids in [0, N); ``is_leader``, ``is_droid``, ``present`` ``[B, N]`` bool. ``positions``:
    ``[B, N, 3]`` or None (see start_round).
    """
    b, n = team.shape
    device = team.device
    if bullets_per_robot is None:
        bullets_per_robot = max(
            bullet_slots_needed(float(w), float(h), float(r))
            for w, h, r in zip(width.tolist(), height.tolist(), gun_cooling_rate.tolist(), strict=True)
        )
    k = n * bullets_per_robot
    zeros = torch.zeros(b, n, dtype=dtype, device=device)
    false = torch.zeros(b, n, dtype=torch.bool, device=device)
    kzeros = torch.zeros(b, k, dtype=dtype, device=device)
    ints = torch.zeros(b, dtype=torch.int64, device=device)
    state = ArenaState(
        x=zeros, y=zeros, heading=zeros, gun_heading=zeros, radar_heading=zeros, velocity=zeros,
        energy=zeros, gun_heat=zeros, box_x=zeros, box_y=zeros,
        distance_remaining=zeros, body_turn_remaining=zeros, gun_turn_remaining=zeros, radar_turn_remaining=zeros,
        max_velocity=zeros + MAX_VELOCITY, max_turn_rate=zeros + MAX_TURN_RATE_RADIANS,
        adjust_gun_for_body=false, adjust_radar_for_gun=false, adjust_radar_for_body=false,
        over_driving=false, in_collision=false, alive=false,
        robot_state=torch.full((b, n), STATE_DEAD, dtype=torch.int64, device=device),
        present=present, team=team, is_leader=is_leader & present, is_droid=is_droid & present,
        bullet_active=torch.zeros(b, k, dtype=torch.bool, device=device),
        bullet_x=kzeros, bullet_y=kzeros, bullet_last_x=kzeros, bullet_last_y=kzeros,
        bullet_heading=kzeros, bullet_power=kzeros,
        bullet_owner=torch.arange(n, device=device).repeat_interleave(bullets_per_robot).expand(b, k).contiguous(),
        width=width.to(dtype), height=height.to(dtype), gun_cooling_rate=gun_cooling_rate.to(dtype),
        inactivity_time=inactivity_time, round_tail_turns=round_tail_turns,
        time=ints, round=ints, total_turns=ints, inactive_turn_count=ints,
        inactivity_energy=torch.zeros(b, dtype=dtype, device=device),
        round_over=torch.zeros(b, dtype=torch.bool, device=device), decided_turn=ints - 1,
        seed=seed, battle_id=battle_id,
    )  # fmt: skip
    return start_round(state, None, positions)


class Arena:
    """B identical battles built from an ``ArenaConfig``, stepped one turn per call.

    Examples:
        >>> arena = Arena(ArenaConfig(num_battles=4))
        >>> state = arena.reset()
        >>> state, events = arena.step(state, Commands.idle(4, 10))
        >>> tuple(state.x.shape), int(state.time[0])
        ((4, 10), 1)
    """

    def __init__(self, config: ArenaConfig, battle_ids: Tensor | None = None) -> None:
        self.config = config
        self.device = torch.device(config.device)
        self.dtype = config.torch_dtype
        b = config.num_battles
        self.battle_ids = torch.arange(b, device=self.device) if battle_ids is None else battle_ids.to(self.device)
        team, leader = team_layout(config.teams)
        kinds = list(config.kinds) if config.kinds is not None else ["advanced"] * config.num_robots
        self.team = torch.tensor(team, device=self.device).expand(b, -1).contiguous()
        self.is_leader = torch.tensor(leader, device=self.device).expand(b, -1).contiguous()
        self.is_droid = torch.tensor([k == "droid" for k in kinds], device=self.device).expand(b, -1).contiguous()
        self.geometry = make_geometry(config.backend)

    def reset(self, seed: int | None = None, positions: Tensor | None = None) -> ArenaState:
        """A fresh battle state at round 0 (``seed`` overrides the config's)."""
        cfg = self.config
        b = cfg.num_battles
        ones = torch.ones(b, device=self.device)
        ints = torch.ones(b, dtype=torch.int64, device=self.device)
        return new_state(
            width=ones * cfg.width,
            height=ones * cfg.height,
            team=self.team,
            is_leader=self.is_leader,
            is_droid=self.is_droid,
            present=torch.ones_like(self.is_leader),
            gun_cooling_rate=ones * cfg.gun_cooling_rate,
            inactivity_time=ints * cfg.inactivity_time,
            round_tail_turns=ints * cfg.round_tail_turns,
            seed=ints * (cfg.seed if seed is None else seed),
            battle_id=self.battle_ids,
            bullets_per_robot=cfg.bullets_per_robot,
            dtype=self.dtype,
            positions=positions,
        )

    def step(self, state: ArenaState, commands: Commands, validate: bool = True) -> tuple[ArenaState, TurnEvents]:
        """One turn (see ``paltorch.arena.step.step``), with the config's backend."""
        if self.config.backend == "numba":
            from paltorch.compiled.arena.step import step_state

            if validate:
                commands.validate()
            return step_state(state, commands)
        return step(state, commands, validate, self.geometry)

    def next_round(self, state: ArenaState, mask: Tensor | None = None) -> ArenaState:
        """Starts the next round in the battles ``mask`` (default: those whose round is done)."""
        mask = state.round_done if mask is None else mask
        if self.config.backend == "numba":
            from paltorch.compiled.arena.spawn import start_round_state

            return start_round_state(state, mask)
        return start_round(state, mask)


__all__ = [
    "Arena",
    "ArenaConfig",
    "make_geometry",
    "new_state",
    "team_layout",
    "check_backend",
    "check_field_size",
    "check_robot_kind",
]
