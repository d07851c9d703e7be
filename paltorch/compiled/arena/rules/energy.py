"""Energy changes, disabling, the inactivity rule, scalar; twin of ``paltorch.arena.rules.energy``
(RobotPeer.setEnergy / zap, Battle.resetInactiveTurnCount; spec §10, §11).

The compiled turn calls ``account_activity`` once per energy loss, in Robocode's order, where the
torch engine sums the losses of a phase first.
"""

from __future__ import annotations

from paltorch.arena.constants import (
    DISABLED_ENERGY_THRESHOLD,
    INACTIVITY_ENERGY_QUANTUM,
    INACTIVITY_ZAP,
    INACTIVITY_ZAP_THRESHOLD,
)
from paltorch.compiled.arena.jit import jit


@jit
def clamp_disabled(energy: float) -> tuple[float, bool]:
    """``RobotPeer.setEnergy``: an energy below 0.01 becomes exactly 0 (the robot is disabled).

    Returns:
        energy, zeroed (the robot's distance and body turn remaining must be zeroed).
    """
    if energy < DISABLED_ENERGY_THRESHOLD:
        return 0.0, True
    return energy, False


@jit
def account_activity(inactivity_energy: float, loss: float) -> tuple[float, bool]:
    """``Battle.resetInactiveTurnCount``: a loss adds up; each full 10 resets the counter.

    Robocode's loop (``while e >= 10: e -= 10``); a gain (``loss < 0``) is ignored.

    Returns:
        remainder, reset.
    """
    if loss < 0:
        return inactivity_energy, False
    e = inactivity_energy + loss
    reset = False
    while e >= INACTIVITY_ENERGY_QUANTUM:
        e = e - INACTIVITY_ENERGY_QUANTUM
        reset = True
    return e, reset


@jit
def zap(energy: float) -> tuple[float, bool, bool]:
    """``RobotPeer.zap`` of a living robot: at 0 it is killed, else it loses 0.1 (below 0.1 -> 0).

    Returns:
        energy, killed, zeroed (remaining distance and body turn to zero).
    """
    if energy == 0:
        return energy, True, False
    drained = energy - INACTIVITY_ZAP
    if drained < INACTIVITY_ZAP_THRESHOLD:
        return 0.0, False, True
    return drained, False, False
