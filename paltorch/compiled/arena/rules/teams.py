"""Team rules, scalar; twin of ``paltorch.arena.rules.teams`` (RobotPeer.kill, TeamRobotProxy,
Battle.oneTeamRemaining; spec §10.3, §12, §14).

``leader_death_damage`` answers for one robot at the moment a leader dies (Robocode applies the
penalty inside ``kill``, to the teammates alive then), where the torch function takes a phase's
deaths together.
"""

from __future__ import annotations

from paltorch.arena.commands import NO_MESSAGE
from paltorch.arena.constants import LEADER_DEATH_DAMAGE
from paltorch.compiled.arena.jit import jit, jit_inline


@jit_inline
def leader_death_damage(b: int, st, dead: int, robot: int) -> float:
    """Energy ``robot`` loses because ``dead`` died now: 30 if ``dead`` leads its team and ``robot``
    is another living member of it, else 0."""
    if robot == dead or not st.is_leader[b, dead] or not st.alive[b, robot]:
        return 0.0
    return LEADER_DEATH_DAMAGE if st.team[b, robot] == st.team[b, dead] else 0.0


@jit
def deliver_messages(message: int, alive: bool) -> int:
    """The broadcast a sender dispatches this turn: its code if it lives, else -1 (spec §12.2)."""
    return message if alive else NO_MESSAGE


@jit_inline
def teams_alive(b: int, st) -> int:
    """Number of teams of battle ``b`` with a living robot (team ids are in ``[0, N)``)."""
    n = st.x.shape[1]
    count = 0
    for t in range(n):
        for i in range(n):
            if st.alive[b, i] and st.team[b, i] == t:
                count += 1
                break
    return count


@jit_inline
def surviving_team(b: int, st) -> int:
    """The team of the living robots of battle ``b`` if exactly one team is left, else -1."""
    if teams_alive(b, st) != 1:
        return -1
    for i in range(st.x.shape[1]):
        if st.alive[b, i]:
            return st.team[b, i]
    return -1
