"""Small scene builders for arena tests: robots placed by hand, commands by name."""

from __future__ import annotations

import math

import torch

from paltorch.arena import ArenaState, Commands, new_state, step


def scene(
    robots: list[tuple[float, float, float]],
    teams: list[int] | None = None,
    leaders: list[bool] | None = None,
    droids: list[bool] | None = None,
    width: float = 800,
    height: float = 600,
    cooling: float = 0.1,
    inactivity: int = 450,
) -> ArenaState:
    """One battle with robots at (x, y, heading in degrees)."""
    n = len(robots)
    pos = torch.tensor([[x, y, math.radians(h)] for x, y, h in robots], dtype=torch.float64)[None]
    return new_state(
        width=torch.tensor([float(width)], dtype=torch.float64),
        height=torch.tensor([float(height)], dtype=torch.float64),
        team=torch.tensor([teams if teams is not None else list(range(n))]),
        is_leader=torch.tensor([leaders or [False] * n]),
        is_droid=torch.tensor([droids or [False] * n]),
        present=torch.ones(1, n, dtype=torch.bool),
        gun_cooling_rate=torch.tensor([cooling], dtype=torch.float64),
        inactivity_time=torch.tensor([inactivity]),
        round_tail_turns=torch.tensor([0]),
        seed=torch.tensor([0]),
        battle_id=torch.tensor([0]),
        positions=pos,
    )


def commands(n: int, b: int = 1, **setters: dict[int, float]) -> Commands:
    """``commands(2, distance={0: 100}, fire_power={1: 3})``: set fields for some robots."""
    c = Commands.idle(b, n)
    mask_of = {"fire_power": "fire", "message": None, "scan": None}
    for name, per_robot in setters.items():
        value = getattr(c, name)
        mask = mask_of.get(name, "set_" + name)
        for i, v in per_robot.items():
            value[:, i] = v
            if mask:
                getattr(c, mask)[:, i] = True
    return c


def run(state: ArenaState, cmd: Commands, turns: int):
    """Steps ``turns`` times with the same commands the first turn and idle ones after."""
    events = []
    n = state.num_robots
    for t in range(turns):
        state, ev = step(state, cmd if t == 0 else Commands.idle(state.num_battles, n))
        events.append(ev)
    return state, events
