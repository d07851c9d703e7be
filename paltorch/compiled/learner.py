"""The PAL learner of one battle, scalar: the twin of ``EpsilonGreedyPolicy``, ``PersonalityReward``,
``TabularQLearner`` and ``RoundRecorder`` (DESIGN §2a, §3.5-§3.7).

The TorchRL modules are the public API and the reference semantics; these functions are the same
arithmetic for one battle, agent by agent, so that the fused loop (``paltorch.compiled.loop``)
gives the same numbers bit for bit:

- ``choose_actions``: epsilon-greedy over the agent's own Q-table row, with the numbers of its own
  lanes of the battle's EXPLORATION stream at the battle's call counter (a random action
  ``int(u1 * A)`` if ``u0 < epsilon``, else the greedy action with ties broken by the largest key
  ``u[2 + a]``, the first on equal keys, as ``torch.argmax``); it also remembers ``(s, a)``
  (``TabularQLearner.remember_choices``) and counts the choice (``RoundRecorder.count_choices``).
- ``learn_role``: Eq. 3 ``r_adj = r_base * factor[team, robot, running action]`` (``loss_factor`` when
  ``r_base < 0``, ``learner.reward_adjustment``) and the in-place Eq. 1 update
  ``Q(s, a) += alpha (r_adj + gamma max Q(s') (1 - terminal) - Q(s, a))``, the bootstrap read before
  the write, in torch's operation order.
- ``record_round``: the round's row of ``RoundRecorder`` (robot EDs, decisive turn, winner, shots,
  hits, turns fought, action counts). The team ED, a mean over the team's robots, is left to torch
  (``paltorch.loops.fused_loop.FusedLoop``), whose reduction order of ``mean`` is its own.

Every array is a zero-copy numpy view of the torch modules' tensors (``learn_arrays``,
``record_arrays``): the fused loop and the TorchRL modules share one state.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from paltorch.compiled.arena import rng
from paltorch.compiled.arena.jit import jit
from paltorch.pal.qtable import _LANES

NUM_ROLES = 3  # ROLES order: commander, driver, gunner

# The policy's, the transform's and the learner's tensors, per role where they differ in A.
LEARN_FIELDS = (
    "q_commander", "q_driver", "q_gunner",  # [B, T, R, S, A] float64 Q-tables (QTables.tables)
    "start_state_commander", "start_state_driver", "start_state_gunner",  # [B, T, R] int64 s of the running action
    "start_action_commander", "start_action_driver", "start_action_gunner",  # [B, T, R] int64 its a
    "factor_commander", "factor_driver", "factor_gunner",  # [B, T, R, A] float64 Eq. 3 factors (base reward >= 0)
    "loss_factor_commander", "loss_factor_driver", "loss_factor_gunner",  # [B, T, R, A] float64 (base reward < 0)
    "seed", "battle_ids", "calls",  # [B] int64: the policy's stream keys and call counter
)  # fmt: skip
LearnArrays = namedtuple("LearnArrays", LEARN_FIELDS)

# RoundRecorder's tensors (team_ed excepted)
RECORD_FIELDS = (
    "done_rounds",  # [B] int64 rounds finished
    "robot_ed",  # [B, rounds, N] float64
    "decided_turn", "winner",  # [B, rounds] int64
    "shots", "hits", "teammate_hits", "turns_fought",  # [B, rounds, N] int32
    "actions_commander", "actions_driver", "actions_gunner",  # [B, rounds, T, A] int32 choices per round
    "round_actions_commander", "round_actions_driver", "round_actions_gunner",  # [B, T, A] int32 this round's
)  # fmt: skip
RecordArrays = namedtuple("RecordArrays", RECORD_FIELDS)

_ROLES = ("commander", "driver", "gunner")


def _view(t) -> np.ndarray:
    """The numpy array sharing ``t``'s memory (a contiguous CPU tensor)."""
    if not t.is_contiguous() or t.device.type != "cpu":
        raise ValueError("the fused loop needs contiguous CPU tensors")
    return t.detach().numpy()


def learn_arrays(policy, reward_transform, learner) -> LearnArrays:
    """``LearnArrays`` viewing an ``EpsilonGreedyPolicy``, a ``PersonalityReward`` and a ``TabularQLearner``."""
    tables = learner.tables.tables
    return LearnArrays(
        *(_view(tables[r]) for r in _ROLES),
        *(_view(getattr(learner, f"start_state_{r}")) for r in _ROLES),
        *(_view(getattr(learner, f"start_action_{r}")) for r in _ROLES),
        *(_view(getattr(reward_transform, f"factor_{r}")) for r in _ROLES),
        *(_view(getattr(reward_transform, f"loss_factor_{r}")) for r in _ROLES),
        _view(policy.seed),
        _view(policy.battle_ids),
        _view(policy.calls),
    )


def record_arrays(recorder) -> RecordArrays:
    """``RecordArrays`` viewing a ``RoundRecorder``."""
    c = recorder.counts
    return RecordArrays(
        _view(recorder.done_rounds),
        _view(recorder.robot_ed),
        _view(recorder.decided_turn),
        _view(recorder.winner),
        *(_view(c[k]) for k in ("shots", "hits", "teammate_hits", "turns_fought")),
        *(_view(recorder.actions[r]) for r in _ROLES),
        *(_view(recorder.round_actions[r]) for r in _ROLES),
    )


@jit
def greedy_random_ties(q, row: int, key_of, lane0: int, num_actions: int) -> int:
    """``greedy_random_ties`` of one agent: among the actions of maximal ``q[row, a]``, the one with
    the largest key ``key_of[lane0 + a]`` (the first on equal keys)."""
    best = q[row, 0]
    for a in range(1, num_actions):
        if q[row, a] > best:
            best = q[row, a]
    chosen = -1
    chosen_key = -1.0
    for a in range(num_actions):
        key = key_of[lane0 + a] if q[row, a] == best else -1.0
        if chosen < 0 or key > chosen_key:
            chosen, chosen_key = a, key
    return chosen


@jit
def choose_role(
    b: int, role: int, q, start_state, start_action, round_actions, state_index, choosing, actions,
    seed: int, battle_id: int, counter: int, epsilon: float, keys,
) -> None:  # fmt: skip
    """``EpsilonGreedyPolicy`` for one role of battle ``b`` (its agents that choose), then
    ``remember_choices`` and ``count_choices``. ``keys``: scratch of ``_LANES`` floats."""
    teams, per_team, num_states, num_actions = q.shape[1], q.shape[2], q.shape[3], q.shape[4]
    key = rng.stream_key(seed, battle_id, rng.EXPLORATION, counter)
    for i in range(teams * per_team):
        if not choosing[role, b, i]:
            continue
        t, r = i // per_team, i % per_team
        s = state_index[b, i]
        lane = (role * teams * per_team + i) * _LANES
        for k in range(2 + num_actions):
            keys[k] = rng.uniform_of_key(key, lane + k)
        random = int(keys[1] * num_actions)
        if random > num_actions - 1:
            random = num_actions - 1
        greedy = greedy_random_ties(q[b, t, r], s, keys, 2, num_actions)
        chosen = random if keys[0] < epsilon else greedy
        actions[role, b, i] = chosen
        start_state[b, t, r] = s
        start_action[b, t, r] = chosen
        round_actions[b, t, chosen] += 1
    _ = num_states


@jit
def q_update(q, s: int, a: int, reward: float, s_next: int, terminal: bool, alpha: float, gamma: float) -> None:
    """Eq. 1 in place on one agent's table ``q [S, A]`` (``TabularQLearner.apply``'s operations)."""
    q_sa = q[s, a]
    bootstrap = q[s_next, 0]
    for k in range(1, q.shape[1]):
        if q[s_next, k] > bootstrap:
            bootstrap = q[s_next, k]
    target = reward + gamma * (0.0 if terminal else bootstrap)
    q[s, a] = q_sa + alpha * (target - q_sa)


@jit
def learn_role(
    b: int, role: int, q, start_state, start_action, factor, loss_factor, completed, terminal, reward,
    running_action, state_index, alpha: float, gamma: float,
) -> None:  # fmt: skip
    """``PersonalityReward`` (Eq. 3) and ``TabularQLearner.update`` (Eq. 1) for one role of battle
    ``b``: every agent whose action completed at this turn learns once. ``factor`` multiplies a base
    reward >= 0, ``loss_factor`` a negative one (``learner.reward_adjustment``)."""
    teams, per_team = q.shape[1], q.shape[2]
    for i in range(teams * per_team):
        if not completed[role, b, i]:
            continue
        t, r = i // per_team, i % per_team
        base, action = reward[role, b, i], running_action[role, b, i]
        adjusted = base * (loss_factor[b, t, r, action] if base < 0.0 else factor[b, t, r, action])
        q_update(q[b, t, r], start_state[b, t, r], start_action[b, t, r], adjusted, state_index[b, i],
                 terminal[role, b, i], alpha, gamma)  # fmt: skip


@jit
def record_role(b: int, col: int, actions, round_actions) -> None:
    """A round's action counts of one role into its row, and a fresh count for the next round."""
    for t in range(round_actions.shape[1]):
        for a in range(round_actions.shape[2]):
            actions[b, col, t, a] = round_actions[b, t, a]
            round_actions[b, t, a] = 0


@jit
def robot_ed(energy_final: float, energy_start: float, turns_fought: int) -> float:
    """``paltorch.metrics.energy_derivative.robot_ed`` of one robot (DESIGN §3.7)."""
    return (energy_final - energy_start) / float(max(turns_fought, 1))
