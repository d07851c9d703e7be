"""The compiled Robocode turn of one battle (mirrors ``paltorch.arena``, rule by rule).

``step_state`` and ``start_round_state`` run the kernels on torch states (tests, conformance);
``step_battles`` / ``start_rounds`` are the parallel kernels over battles, ``step_battle`` /
``start_round`` the per-battle functions that other kernels call.
"""

from paltorch.compiled.arena.spawn import start_round, start_round_state, start_rounds
from paltorch.compiled.arena.step import StepScratch, make_scratch, step_battle, step_battles, step_state

__all__ = [
    "StepScratch",
    "make_scratch",
    "start_round",
    "start_round_state",
    "start_rounds",
    "step_battle",
    "step_battles",
    "step_state",
]
