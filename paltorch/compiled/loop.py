"""The fused training loop: policy, env turn, Eq. 3, Eq. 1 and round records of one battle,
for many turns per call (DESIGN §2a; ``training.loop=fused``).

One call of ``play`` advances every battle that has rounds left by up to ``turns`` turns, each
battle on its own (battles share nothing), in parallel over battles (``jit.over_battles``). A
battle's turn is the TorchRL loop's step for that battle, in its order:

1. ``EpsilonGreedyPolicy`` for the agents that choose (``choose_role``), which also remembers the
   choice (``TabularQLearner``) and counts it (``RoundRecorder.count_choices``); the call counter +1;
2. ``BattleEnv.step`` (``engine.step_battle``: programs, arena, perception, Eq. 2 rewards), without
   what nothing reads: the Table 2 states of agents that neither learn nor choose, and the PAL
   perception and commands of scripted robots;
3. ``PersonalityReward`` (per robot's preference vector) and the Eq. 1 update of every agent whose action completed (``learn_role``);
4. at the end of a round (done or truncated): its ``RoundRecorder`` row, and the next round's reset
   (``engine.reset_battle``), as ``step_and_maybe_reset`` does.

A battle that has played all its rounds stops (the TorchRL loop keeps stepping it, untouched by the
learner and the recorder, so every recorded number is the same). All state lives in the env's
``CompiledBattles`` buffers and in zero-copy views of the policy's, the transform's, the learner's
and the recorder's tensors, so the TorchRL modules, checkpoints and resume see one state.
``paltorch.loops.fused_loop.FusedLoop`` drives it from Python (kept apart: numba's cache of a
kernel is invalidated by any edit of its file).
"""

from __future__ import annotations

from collections import namedtuple

from paltorch.compiled import engine
from paltorch.compiled.arena.jit import jit_inline, jit_nogil
from paltorch.compiled.learner import choose_role, learn_role, record_role, robot_ed

# The scalars of a call (one compiled signature).
LoopSettings = namedtuple("LoopSettings", ("alpha", "gamma", "epsilon", "rounds", "turns"))


@jit_inline
def record_round(b: int, st, env, rec) -> None:
    """``RoundRecorder.end_rounds`` for battle ``b``, whose round ended at this turn."""
    col = rec.done_rounds[b]
    for i in range(st.x.shape[1]):
        rec.robot_ed[b, col, i] = robot_ed(env.energy_final[b, i], env.energy_start[b, i], env.turns_fought[b, i])
        rec.shots[b, col, i] = env.shots[b, i]
        rec.hits[b, col, i] = env.hits[b, i]
        rec.teammate_hits[b, col, i] = env.teammate_hits[b, i]
        rec.turns_fought[b, col, i] = env.turns_fought[b, i]
    rec.decided_turn[b, col] = st.time[b]
    rec.winner[b, col] = env.winner[b]
    record_role(b, col, rec.actions_commander, rec.round_actions_commander)
    record_role(b, col, rec.actions_driver, rec.round_actions_driver)
    record_role(b, col, rec.actions_gunner, rec.round_actions_gunner)
    rec.done_rounds[b] = col + 1


@jit_inline
def play_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, lrn, rec,
                cfg, keys, played) -> None:  # fmt: skip
    """Up to ``cfg.turns`` turns of battle ``b`` (fewer if it plays its last round); ``played[b]``
    gets the number of turns played."""
    turns = 0
    while rec.done_rounds[b] < cfg.rounds and turns < cfg.turns:
        seed, battle_id, counter = lrn.seed[b], lrn.battle_ids[b], lrn.calls[b]
        lrn.calls[b] = counter + 1
        state, choosing, actions = rep.state_index, env.choosing, env.actions
        choose_role(
            b,
            0,
            lrn.q_commander,
            lrn.start_state_commander,
            lrn.start_action_commander,
            rec.round_actions_commander,
            state,
            choosing,
            actions,
            seed,
            battle_id,
            counter,
            cfg.epsilon,
            keys,
        )
        choose_role(
            b,
            1,
            lrn.q_driver,
            lrn.start_state_driver,
            lrn.start_action_driver,
            rec.round_actions_driver,
            state,
            choosing,
            actions,
            seed,
            battle_id,
            counter,
            cfg.epsilon,
            keys,
        )
        choose_role(
            b,
            2,
            lrn.q_gunner,
            lrn.start_state_gunner,
            lrn.start_action_gunner,
            rec.round_actions_gunner,
            state,
            choosing,
            actions,
            seed,
            battle_id,
            counter,
            cfg.epsilon,
            keys,
        )
        engine.step_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, False)
        learn_role(
            b,
            0,
            lrn.q_commander,
            lrn.start_state_commander,
            lrn.start_action_commander,
            lrn.factor_commander,
            lrn.loss_factor_commander,
            rep.completed,
            rep.terminal,
            rep.reward,
            pal.action,
            rep.state_index,
            cfg.alpha,
            cfg.gamma,
        )
        learn_role(
            b,
            1,
            lrn.q_driver,
            lrn.start_state_driver,
            lrn.start_action_driver,
            lrn.factor_driver,
            lrn.loss_factor_driver,
            rep.completed,
            rep.terminal,
            rep.reward,
            pal.action,
            rep.state_index,
            cfg.alpha,
            cfg.gamma,
        )
        learn_role(
            b,
            2,
            lrn.q_gunner,
            lrn.start_state_gunner,
            lrn.start_action_gunner,
            lrn.factor_gunner,
            lrn.loss_factor_gunner,
            rep.completed,
            rep.terminal,
            rep.reward,
            pal.action,
            rep.state_index,
            cfg.alpha,
            cfg.gamma,
        )
        turns += 1
        if env.done[b] or env.truncated[b]:
            record_round(b, st, env, rec)
            engine.reset_battle(b, st, positions, pal, per, sam, nxt, rep, tac, env, True)
    played[b] = turns  # fmt: skip


@jit_nogil
def _play_range(st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, lrn, rec, cfg,
                keys, played, lo: int, hi: int) -> None:  # fmt: skip
    """``play_battle`` of battles ``lo .. hi - 1`` (``keys [B, L]``: per-battle scratch of the policy)."""
    for b in range(lo, hi):
        play_battle(b, st, cmd, ev, scratch, pal, per, sam, nxt, rep, tac, env, max_round_turns, positions, lrn,
                    rec, cfg, keys[b], played)  # fmt: skip
