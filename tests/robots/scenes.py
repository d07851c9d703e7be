"""Drawn scenes for robot-program tests: two teams of five, robots placed by hand."""

from __future__ import annotations

import torch

from paltorch.arena import ArenaState
from paltorch.robots.perception import Perception
from tests.arena.helpers import scene

TEAMS = [0] * 5 + [5] * 5
LEADERS = [True, False, False, False, False] * 2


def two_teams(robots: list[tuple[float, float, float]], droids: list[bool] | None = None) -> ArenaState:
    """Ten robots at (x, y, heading in degrees): 0-4 team 0 (leader 0), 5-9 team 1 (leader 5)."""
    assert len(robots) == 10
    return scene(robots, teams=TEAMS, leaders=LEADERS, droids=droids)


def spread_out() -> list[tuple[float, float, float]]:
    """Team 0 on the left, team 1 on the right, far from each other."""
    left = [(100.0, 100.0 + 100 * i, 0.0) for i in range(5)]
    right = [(700.0, 100.0 + 100 * i, 0.0) for i in range(5)]
    return left + right


def knowing(state: ArenaState, pairs: dict[tuple[int, int], tuple[float, float]]) -> Perception:
    """A perception where observer i knows robot j at (x, y) (scanned now, at rest)."""
    p = Perception.empty(1, state.num_robots, state.x.dtype)
    for (i, j), (x, y) in pairs.items():
        p.known[0, i, j] = True
        p.x[0, i, j], p.y[0, i, j] = x, y
        p.seen_time[0, i, j] = int(state.time[0])
    return p


def tracks_of_all(state: ArenaState, observer: int) -> dict[tuple[int, int], tuple[float, float]]:
    """Exact positions of every other robot, as ``knowing`` pairs for one observer."""
    return {
        (observer, j): (float(state.x[0, j]), float(state.y[0, j])) for j in range(state.num_robots) if j != observer
    }


def ids(*values: int) -> torch.Tensor:
    return torch.tensor([list(values)])
