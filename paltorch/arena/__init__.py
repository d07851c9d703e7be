"""The batched Robocode 1.9.3.9 engine in pure torch (no torchrl, no hydra).

``Arena(ArenaConfig(...))`` builds B battles; ``step(state, commands)`` advances all of them by one
turn and returns the new ``ArenaState`` and the turn's ``TurnEvents``.
"""

from paltorch.arena.arena import Arena, make_geometry, new_state, team_layout
from paltorch.arena.commands import NO_MESSAGE, Commands
from paltorch.arena.config import ArenaConfig
from paltorch.arena.events import TurnEvents
from paltorch.arena.spawn import start_round
from paltorch.arena.state import ArenaState
from paltorch.arena.step import TORCH_GEOMETRY, Geometry, step

__all__ = [
    "Arena",
    "ArenaConfig",
    "ArenaState",
    "Commands",
    "Geometry",
    "NO_MESSAGE",
    "TORCH_GEOMETRY",
    "TurnEvents",
    "make_geometry",
    "new_state",
    "start_round",
    "step",
    "team_layout",
]
