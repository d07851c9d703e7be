"""Building the PAL learner and its TorchRL loop: ``build`` (env, personality transform, policy,
learner) and ``learn`` (the manual loop of torchrl-facts §5 until every battle finished its rounds).

``paltorch.training.run`` is the configured run on top of these; ``paltorch.replay`` builds its
replays with ``build`` too (this module imports neither, so there is no import circle).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor
from torchrl.envs import TransformedEnv

from paltorch.envs import BattleEnv
from paltorch.loops import check_loop
from paltorch.metrics.energy_derivative import team_ed
from paltorch.pal.dqn import DQNLearner, NeuralAgents, NeuralEpsilonGreedyPolicy
from paltorch.pal.models import check_catalog, is_vector
from paltorch.pal.personality import ROLES, check_adjustment
from paltorch.pal.ppo import NeuralActorCritic, NeuralSamplingPolicy, PPOLearner
from paltorch.pal.qtable import EpsilonGreedyPolicy, QTables, TabularQLearner
from paltorch.pal.transforms import PersonalityReward


@dataclass
class LearnResult:
    """Per battle and round: the team ED of both teams, the round length and the winner."""

    team_ed: Tensor  # [B, rounds, T]
    decided_turn: Tensor  # [B, rounds] int64
    winner: Tensor  # [B, rounds] int64, 0 draw, 1 team 0, 2 team 1
    turns: int  # battle-turns simulated


def build(
    num_battles: int,
    opponent: str | Sequence[str] = "static",
    personality: dict | None = None,
    alpha: float = 0.1,
    gamma: float = 0.9,
    epsilon: float = 0.1,
    seed: int = 0,
    reward_adjustment: str = "scale",
    opponent_personality: dict | None = None,
    tallies: dict | None = None,
    personalities: dict | None = None,
    learner: str = "tabular",
    neural: dict | None = None,
    **env_kwargs,
) -> tuple[TransformedEnv, EpsilonGreedyPolicy | NeuralEpsilonGreedyPolicy, TabularQLearner | DQNLearner]:
    """The env (with the personality transform), the policy and the learner of one or more cases.

    ``personality``: role -> team 0's personality spec (``paltorch.pal.models``: a name, a vector
    ``[A_S, A_N, A_T, A_F]`` or a list of one per robot), the same for every battle, or a list of
    ``B`` specs (one per battle); default ``none``. ``opponent_personality``: the same for team 1
    (a learning opponent's agents; default ``none``). ``tallies``: role -> one ``[S, N, T, F]`` row
    per action (default: Tables 3-5). ``personalities``: the named personalities (default: the
    paper's five). ``reward_adjustment``: Eq. 3 on negative base rewards (``PersonalityReward``;
    ``scale`` is the paper's). ``env_kwargs`` go to ``BattleEnv`` (e.g. ``battle_ids``, ``tactics``,
    ``max_round_turns``, ``robots_per_team``).
    """
    check_adjustment("reward_adjustment", reward_adjustment)
    teams = [_per_battle(personality, num_battles, "personality"),
             _per_battle(opponent_personality, num_battles, "opponent_personality")]  # fmt: skip
    base = BattleEnv(num_battles=num_battles, opponent=opponent, seed=seed, **env_kwargs)
    table = {role: [[teams[0][role][b], teams[1][role][b]] for b in range(num_battles)] for role in ROLES}
    transform = PersonalityReward(
        table, dtype=base.float_dtype, adjustment=reward_adjustment, robots_per_team=base.robots_per_team,
        tallies=tallies, catalog=None if personalities is None else check_catalog("personalities", personalities),
    )  # fmt: skip
    env = TransformedEnv(base, transform)
    if learner != "tabular":
        return (env, *_neural(learner, base, gamma, epsilon, seed, dict(neural or {})))
    tables = QTables(num_battles, 2, base.robots_per_team, dtype=base.float_dtype, device=base.device)
    policy = EpsilonGreedyPolicy(tables, epsilon, seed=seed, battle_ids=base.battle_ids)
    learner = TabularQLearner(tables, alpha=alpha, gamma=gamma)
    return env, policy, learner


def _neural(learner: str, base: BattleEnv, gamma: float, epsilon: float, seed: int, keys: dict):
    """The policy and learner of a neural ``learner`` over ``base``'s battles."""
    if learner not in ("dqn", "ppo"):
        raise ValueError(f"learner.name must be one of ['tabular', 'dqn', 'ppo'], got {learner!r}")
    learning = torch.tensor([[True, o == "learning"] for o in base.opponents])  # [B, T] the teams that learn
    layout = (base.num_battles, 2, base.robots_per_team, base.observation, keys["share"], list(keys["hidden"]), seed,
              base.battle_ids, learning)  # fmt: skip
    device = keys.get("device") or "cpu"  # learner.device: the networks' (initialised on the CPU, then moved)
    if learner == "ppo":
        agents = NeuralActorCritic(*layout).networks_to(device)
        policy = NeuralSamplingPolicy(agents, seed=seed, battle_ids=base.battle_ids)
        ppo = PPOLearner(agents, gamma=gamma, lr=keys["lr"], rollout_turns=keys["rollout_turns"], epochs=keys["epochs"],
                         clip_epsilon=keys["clip_epsilon"], gae_lambda=keys["gae_lambda"],
                         entropy_coef=keys["entropy_coef"], critic_coef=keys["critic_coef"])  # fmt: skip
        return policy, ppo
    agents = NeuralAgents(*layout).networks_to(device)
    policy = NeuralEpsilonGreedyPolicy(agents, epsilon, keys["epsilon_start"], keys["epsilon_turns"], seed=seed,
                                       battle_ids=base.battle_ids)  # fmt: skip
    dqn = DQNLearner(
        agents, gamma=gamma, lr=keys["lr"], batch_size=keys["batch_size"], buffer_size=keys["buffer_size"],
        update_every=keys["update_every"], updates=keys["updates"], warmup=keys["warmup"], tau=keys["tau"],
        discount=keys["discount"], double_dqn=keys["double_dqn"], seed=seed, battle_ids=base.battle_ids,
    )  # fmt: skip
    return policy, dqn


def _per_battle(personality: dict | None, num_battles: int, key: str) -> dict[str, list]:
    """role -> ``B`` specs from ``build``'s form (one spec for all battles, or one per battle)."""
    personality = dict(personality or {})
    for role in personality:
        if role not in ROLES:
            raise ValueError(f"{key} keys must be roles {list(ROLES)}, got {role!r}")
    out = {}
    for role in ROLES:
        value = personality.get(role, "none")
        out[role] = [value] * num_battles if isinstance(value, str) or is_vector(value) else list(value)
        if len(out[role]) != num_battles:
            raise ValueError(f"{key}[{role!r}] must have {num_battles} entries (one per battle), got {len(out[role])}")
    return out


def learn(
    env: TransformedEnv, policy: EpsilonGreedyPolicy, learner: TabularQLearner, rounds: int, loop: str | None = None
) -> LearnResult:
    """Plays and learns until every battle finished ``rounds`` rounds (the batch moves together).

    ``loop``: ``"torchrl"`` (the manual TorchRL loop below), ``"fused"`` (the compiled loop, numba
    backend; the same numbers) or None (the backend's default, as ``training.loop``).
    """
    if isinstance(rounds, bool) or int(rounds) != rounds or rounds < 1:
        raise ValueError(f"rounds must be an integer >= 1, got {rounds!r}")
    if (
        check_loop(loop, env.base_env.backend, "tabular" if isinstance(learner, TabularQLearner) else "neural")
        == "fused"
    ):
        return _learn_fused(env, policy, learner, rounds)
    b = env.batch_size[0]
    dev = env.device
    ed = torch.zeros(b, rounds, 2, dtype=env.base_env.float_dtype, device=dev)
    decided = torch.zeros(b, rounds, dtype=torch.int64, device=dev)
    winner = torch.zeros(b, rounds, dtype=torch.int64, device=dev)
    done_rounds = torch.zeros(b, dtype=torch.int64, device=dev)
    rows = torch.arange(b, device=dev)
    td = env.reset()
    turns = 0
    while bool((done_rounds < rounds).any()):
        policy(td)
        out, td = env.step_and_maybe_reset(td)
        learner.update(out)
        turns += b
        nxt = out.get("next")
        done = nxt.get("done").squeeze(-1) & (done_rounds < rounds)  # [B]
        col = done_rounds.clamp(max=rounds - 1)
        ed[rows, col] = torch.where(done[:, None], team_ed(nxt.get("robots")), ed[rows, col])
        decided[rows, col] = torch.where(done, nxt.get("turn").squeeze(-1), decided[rows, col])
        winner[rows, col] = torch.where(done, nxt.get("winner").squeeze(-1), winner[rows, col])
        done_rounds = done_rounds + done.to(torch.int64)
    return LearnResult(team_ed=ed, decided_turn=decided, winner=winner, turns=turns)


def _learn_fused(env: TransformedEnv, policy, learner, rounds: int) -> LearnResult:
    """``learn`` with the fused loop (a battle that finished its rounds stops learning; the TorchRL
    loop above keeps updating it, which changes no recorded number)."""
    from paltorch.loops.fused_loop import FusedLoop  # numba only when used
    from paltorch.metrics.rounds import RoundRecorder

    base = env.base_env
    rec = RoundRecorder(base.num_battles, rounds, 2, base.robots_per_team, base.float_dtype, base.device)
    env.reset()
    loop = FusedLoop(env, policy, learner, rec)
    turns = 0
    while bool(rec.active.any()):
        turns += loop.play(512)
    return LearnResult(team_ed=rec.team_ed, decided_turn=rec.decided_turn, winner=rec.winner, turns=turns)
