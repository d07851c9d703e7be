"""``Match`` on the compiled engine for many turns per call: both teams' programs, the arena turn and
``match.play``'s per-round figures of one battle, rounds restarting as they end.

One call of ``play_turns`` advances every battle that has rounds left by up to ``turns`` turns, each
battle on its own (battles share nothing), in parallel over battles (``jit.over_battles``), as the
fused training loop (``paltorch.compiled.loop``) does. A battle's turn is ``Match.step`` followed by
what ``match.play`` reads of it:

1. the PAL robots' uniformly random actions from the EXPLORATION stream (``match.random_actions``);
2. ``engine.step_battle`` (programs, arena, perception) without what nothing reads here (the env's
   rewards and Table 2 states need not be complete: ``full=False``, as in the fused loop);
3. the team totals of ``play`` (damage dealt to enemies, capped at the victim's energy before the
   turn; enemy hits; shots), the winner at the decisive turn and the survivors of each team then;
4. at the end of a round (``ArenaState.round_done``): its decisive turn and winner, and the next
   round (``engine.reset_battle``), as ``Match.restart`` does.

A battle that has played ``rounds`` rounds stops; its figures are those of ``play``, whose lockstep
loop keeps stepping such battles but counts nothing of them. Everything lives in preallocated arrays
(the ``CompiledBattles`` buffers and a ``MatchArrays``); a call allocates nothing per turn.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from paltorch.compiled import engine
from paltorch.compiled.arena.jit import jit_inline, jit_nogil, over_battles
from paltorch.compiled.arena.rng import EXPLORATION, stream_key, uniform_of_key
from paltorch.robots.programs import NUM_ACTIONS, ROLES

_NUM_ACTIONS = tuple(NUM_ACTIONS[r] for r in ROLES)  # commander, driver, gunner
NO_LIMIT = np.iinfo(np.int64).max  # ``rounds`` of a call that never stops a battle

# What ``match.play`` keeps per battle (team index 0 = team a, the robots of team id 0; 1 = team b).
MatchArrays = namedtuple(
    "MatchArrays",
    (
        "played",  # [B] int64 rounds completed
        "winner",  # [B] int64 0 draw / undecided, 1 team a, 2 team b: of the last decisive turn
        "decided_turn",  # [B, C] int64 the decisive turn of round c (rounds beyond capacity C: not kept)
        "round_winner",  # [B, C] int64 its winner (as ``winner``)
        "damage",  # [B, 2] float64 damage the team's bullets dealt to enemies, capped at their energy
        "shots",  # [B, 2] int64 bullets the team fired
        "hits",  # [B, 2] int64 its bullets that hit an enemy
        "survivors",  # [B, 2] int64 living robots of the team at the decisive turns, summed
        "turns",  # [B] int64 turns played by the last call
        "energy_before",  # [B, N] float64 scratch: the energies before the turn
    ),
)
# The scalars of a call (one compiled signature).
MatchSettings = namedtuple("MatchSettings", ("rounds", "turns"))


def match_arrays(battles: int, robots: int, capacity: int) -> MatchArrays:
    """Zeroed ``MatchArrays`` for B battles of N robots, keeping the first ``capacity`` rounds of each."""
    b, n, c = battles, robots, capacity
    i64 = np.int64
    return MatchArrays(
        played=np.zeros(b, i64), winner=np.zeros(b, i64), decided_turn=np.zeros((b, c), i64),
        round_winner=np.zeros((b, c), i64), damage=np.zeros((b, 2)), shots=np.zeros((b, 2), i64),
        hits=np.zeros((b, 2), i64), survivors=np.zeros((b, 2), i64), turns=np.zeros(b, i64),
        energy_before=np.zeros((b, n)),
    )  # fmt: skip


@jit_inline
def random_actions(b: int, st, env) -> None:
    """``match.random_actions`` for battle ``b``'s PAL robots into ``env.actions`` (the scripted robots'
    are never read: they never choose)."""
    n = st.x.shape[1]
    key = stream_key(st.seed[b], st.battle_id[b], EXPLORATION, st.total_turns[b])
    for r in range(3):
        num_actions = _NUM_ACTIONS[r]
        for i in range(n):
            if not env.scripted[b, i]:
                a = int(uniform_of_key(key, r * n + i) * num_actions)
                env.actions[r, b, i] = a if a < num_actions else num_actions - 1


@jit_inline
def count_turn(b: int, st, ev, m) -> None:
    """``match.play``'s figures of battle ``b``'s last turn (its bullets, shots, winner, survivors)."""
    n, k = st.x.shape[1], ev.bullet_victim.shape[1]
    dealt_a, dealt_b = 0.0, 0.0  # summed per turn in slot order, as play's scatter_add
    for s in range(k):
        victim = ev.bullet_victim[b, s]
        if victim < 0:
            continue
        owner_team = 1 if st.team[b, ev.bullet_owner[b, s]] > 0 else 0
        if owner_team == (1 if st.team[b, victim] > 0 else 0):
            continue
        dealt = min(ev.bullet_damage[b, s], m.energy_before[b, victim])
        if owner_team == 0:
            dealt_a += dealt
        else:
            dealt_b += dealt
        m.hits[b, owner_team] += 1
    m.damage[b, 0] += dealt_a
    m.damage[b, 1] += dealt_b
    for i in range(n):
        if ev.fired[b, i]:
            m.shots[b, 1 if st.team[b, i] > 0 else 0] += 1
    if ev.round_decided[b]:
        team = ev.winner_team[b]
        m.winner[b] = 0 if team < 0 else (1 if team == 0 else 2)
        for i in range(n):
            if st.alive[b, i]:
                m.survivors[b, 1 if st.team[b, i] > 0 else 0] += 1


@jit_inline
def play_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, m, cfg,
                has_pal: bool) -> None:  # fmt: skip
    """Up to ``cfg.turns`` turns of battle ``b`` (fewer if it plays its ``cfg.rounds``-th round);
    ``m.turns[b]`` gets the number of turns played."""
    n = st.x.shape[1]
    turns = 0
    while m.played[b] < cfg.rounds and turns < cfg.turns:
        if has_pal:
            random_actions(b, st, env)
        for i in range(n):
            m.energy_before[b, i] = st.energy[b, i]
        engine.step_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, False)
        count_turn(b, st, ev, m)
        turns += 1
        if env.done[b]:  # ArenaState.round_done (no truncation in a match)
            col = m.played[b]
            if col < m.decided_turn.shape[1]:
                m.decided_turn[b, col] = st.decided_turn[b]
                m.round_winner[b, col] = m.winner[b]
            m.played[b] = col + 1
            engine.reset_battle(b, st, positions, pal, per, sam, nxt, rep, tac, env, True)
    m.turns[b] = turns


@jit_nogil
def _play_range(st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, m, cfg,
                has_pal, lo: int, hi: int) -> None:  # fmt: skip
    """``play_battle`` of battles ``lo .. hi - 1``."""
    for b in range(lo, hi):
        play_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, m, cfg,
                    has_pal)  # fmt: skip


def play_turns(battles, m: MatchArrays, turns: int, rounds: int = NO_LIMIT, has_pal: bool = True) -> None:
    """Up to ``turns`` turns of every battle of ``battles`` (a ``CompiledBattles``) that has played
    fewer than ``rounds`` rounds, the figures added to ``m`` (``m.turns``: the turns each played).

    ``has_pal``: draw the PAL robots' random actions (False where every robot is scripted; the draws
    are stateless, so skipping them changes no number)."""
    c = battles
    cfg = MatchSettings(np.int64(rounds), np.int64(turns))
    over_battles(_play_range, c.st.x.shape[0], c.st, c.cmd, c.ev, c.scratch, c.pal, c.per, c.sam, c.nxt, c.rep,
                 c.tac, c.env, c.max_round_turns, c._positions, m, cfg, bool(has_pal))  # fmt: skip
