"""Deep Q-learning of the PAL agents on TorchRL's own modules (``learner=dqn``).

The semi-Markov env is the tabular learner's (``paltorch.pal.qtable``): an agent chooses where its
``mask`` is True, its action runs until it completes, and it learns once per completed action from
the transition (observation when it chose, action, Eq. 3 reward over the action's window,
observation at completion, terminal). The Q-function of a role is a ``QValueActor`` over one
``GroupedMLP`` per replication and team (or robot, ``share``), trained with TorchRL's ``DQNLoss``
(a ``TD0Estimator`` target from a target network kept by ``SoftUpdate``), from a
``TensorDictReplayBuffer`` of one ring per network (``paltorch.pal.buffers``).

**Discount over an action's duration** (``discount``): ``"action"`` (default) discounts once per
completed action, ``target = r + gamma max_a Q'(s', a)``, as Eq. 1 does in the tabular learner;
``"turn"`` discounts per Robocode turn, ``r + gamma^d max_a Q'(s', a)`` for an action that ran
``d`` turns (semi-Markov Q-learning, Bradtke & Duff 1995), through ``TD0Estimator``'s
``steps_to_next_obs`` entry. Terminal transitions (death, the decided round) never bootstrap.

The loss is the squared TD error (``DQNLoss``'s ``l2``), not the Huber loss: Huber's gradient is
the sign of the error wherever it exceeds 1, and Eq. 2 rewards are tens of energy points, so two
personalities' adjusted rewards would give the same updates until the errors were small
(``tests/pal/test_dqn.py``). No reward or target is normalised, for the same reason.

Every replication's networks see only its own transitions and draw their own random numbers
(initial weights, exploration, minibatches: ``paltorch.arena.rng``), and the loss is a sum of
per-network means, so each network's gradient is its own (Adam acts per element): replications
stay independent samples, as in the tabular learner.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import Tensor, nn
from torchrl.data import Categorical
from torchrl.modules import QValueActor
from torchrl.objectives import DQNLoss, SoftUpdate

from paltorch.arena import rng
from paltorch.pal.buffers import group_replay_buffer
from paltorch.pal.networks import GroupLayout, observation_key, role_network
from paltorch.pal.neural import NeuralLearner
from paltorch.pal.personality import ROLES
from paltorch.pal.qtable import _LANES, NUM_ACTIONS, greedy_random_ties
from paltorch.robots.features import num_features

DISCOUNTS = ("action", "turn")  # learner.discount: gamma per completed action (Eq. 1's) or per turn


class NeuralAgents(GroupLayout):
    """The Q-networks of the three roles: ``actors[role]`` is a ``QValueActor`` reading the role's
    observation (``[G, K]`` batches), over the networks of ``GroupLayout``.

    Args:
        num_battles: B. teams: T. robots_per_team: R.
        observation: ``table2`` or ``features`` (``env.observation``). share: ``team`` or ``robot``.
        hidden: the hidden layers' widths. seed: stream seed. battle_ids: ``[B]`` battle ids.
        learning: ``[B, T]`` bool, the teams that learn (default: all).
    """

    def __init__(self, num_battles: int, teams: int, robots_per_team: int, observation: str, share: str,
                 hidden: list[int], seed: int, battle_ids: Tensor, learning: Tensor | None = None) -> None:  # fmt: skip
        super().__init__(num_battles, teams, robots_per_team, share, learning)
        self.observation, self.key = observation, observation_key(observation)
        self.actors = nn.ModuleDict()
        for i, role in enumerate(ROLES):
            module = role_network(observation, robots_per_team, hidden, NUM_ACTIONS[role], self, seed, battle_ids, i)
            spec = Categorical(NUM_ACTIONS[role])
            self.actors[role] = QValueActor(module, in_keys=[self.key], spec=spec, action_space="categorical")

    def values(self, role: str, obs: Tensor) -> Tensor:
        """``obs [B, T, R, ...] -> [B, T, R, A]`` every agent's action values (one batched forward; 0
        for the agents of teams that do not learn)."""
        module = self.actors[role].module[0].module  # the Sequential inside QValueActor's TensorDictModule
        return self.ungrouped(module(self.grouped(obs).to(self.device)))


class NeuralEpsilonGreedyPolicy(TensorDictModuleBase):
    """Epsilon-greedy over ``NeuralAgents``, with a linear epsilon schedule per battle.

    As ``EpsilonGreedyPolicy`` (the same random lanes of the battles' EXPLORATION streams, argmax
    ties broken at random), except that the values come from the networks and epsilon falls from
    ``epsilon_start`` to ``epsilon`` over the battle's first ``epsilon_turns`` turns. (TorchRL's
    ``EGreedyModule`` draws from the global RNG, which would tie a battle's choices to the batch.)
    """

    def __init__(self, agents: NeuralAgents, epsilon: float, epsilon_start: float, epsilon_turns: int,
                 seed: int = 0, battle_ids: Tensor | None = None) -> None:  # fmt: skip
        super().__init__()
        self.agents = agents
        self.in_keys = [(r, k) for r in ROLES for k in (agents.key, "mask")]
        self.out_keys = [(r, "action") for r in ROLES]
        b = agents.num_battles
        self.epsilon, self.epsilon_start, self.epsilon_turns = float(epsilon), float(epsilon_start), int(epsilon_turns)
        self.register_buffer("seed", torch.full((b,), int(seed), dtype=torch.int64))
        ids = torch.arange(b) if battle_ids is None else torch.as_tensor(battle_ids, dtype=torch.int64)
        self.register_buffer("battle_ids", ids)
        self.register_buffer("calls", torch.zeros(b, dtype=torch.int64))  # [B] turns played

    def current_epsilon(self) -> Tensor:
        """``[B]`` float64 epsilon of each battle at its current turn."""
        left = (1.0 - self.calls.to(torch.float64) / max(1, self.epsilon_turns)).clamp(min=0.0)
        return self.epsilon + (self.epsilon_start - self.epsilon) * left

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        eps = self.current_epsilon()  # [B]
        for i, role in enumerate(ROLES):
            obs = tensordict.get((role, self.agents.key))  # [B, T, R(, F)]
            mask = tensordict.get((role, "mask"))  # [B, T, R]
            held = tensordict.get((role, "running_action"), None)
            action = torch.zeros(mask.shape, dtype=torch.int64) if held is None else held.clone()
            chooser = mask.reshape(-1).nonzero()[:, 0]  # [M]
            if chooser.numel():
                t, r = mask.shape[-2:]
                battle, agent_in_battle = chooser // (t * r), chooser % (t * r)
                q = self.agents.values(role, obs).reshape(-1, NUM_ACTIONS[role])[chooser].to(torch.float64)  # [M, A]
                n = q.shape[-1]
                lanes = (i * t * r + agent_in_battle)[:, None] * _LANES + torch.arange(2 + n)
                u = rng.uniform(
                    self.seed, self.battle_ids, rng.EXPLORATION, self.calls, lanes, torch.float64, rows=battle
                )  # fmt: skip  [M, 2+A]
                greedy = greedy_random_ties(q, u[..., 2:])
                random = (u[..., 1] * n).to(torch.int64).clamp(max=n - 1)
                chosen = torch.where(u[..., 0] < eps[battle], random, greedy)
                action.view(-1).index_copy_(0, chooser, chosen)
            tensordict.set((role, "action"), action)
        self.calls += 1
        return tensordict


class DQNLearner(NeuralLearner):
    """Replay, gradient steps and target updates of the three roles' ``NeuralAgents``.

    ``update(step_td, active)`` has ``TabularQLearner.update``'s contract: it remembers the choices
    at t, writes the actions completed at t + 1 into the replay memory, and every ``update_every``
    turns after the first ``warmup`` takes ``updates`` gradient steps (one Adam step over the three
    roles' ``DQNLoss``, then ``SoftUpdate``), each on ``batch_size`` transitions of every network
    from its own replay ring. The schedule counts turns, which every battle of a batch plays alike,
    so it does not depend on the batch.

    Args:
        agents: the networks (shared with the policy). gamma: discount in [0, 1]. lr: Adam's step.
        batch_size: transitions per network and gradient step. buffer_size: transitions each
            network's ring holds. update_every: turns between updates. updates: gradient steps per
            update. warmup: turns played before the first update (the replay rings fill meanwhile).
            tau: the target network's soft-update rate (SoftUpdate's ``tau``). discount: ``action``
            or ``turn`` (see the module docstring). double_dqn: DQNLoss's double DQN target. seed,
            battle_ids: streams. The defaults are ``conf/learner/dqn.yaml``'s.
    """

    def __init__(self, agents: NeuralAgents, gamma: float = 0.9, lr: float = 1e-3, batch_size: int = 32,
                 buffer_size: int = 1000, update_every: int = 4, updates: int = 1, warmup: int = 200,
                 tau: float = 0.01, discount: str = "action", double_dqn: bool = False, seed: int = 0,
                 battle_ids: Tensor | None = None) -> None:  # fmt: skip
        super().__init__()
        if discount not in DISCOUNTS:
            raise ValueError(f"learner.discount must be one of {list(DISCOUNTS)}, got {discount!r}")
        self.agents, self.gamma, self.discount = agents, float(gamma), discount
        self.batch_size, self.update_every, self.updates = int(batch_size), int(update_every), int(updates)
        self.warmup = int(warmup)
        b, t, r = agents.num_battles, agents.teams, agents.robots_per_team
        ids = torch.arange(b) if battle_ids is None else torch.as_tensor(battle_ids, dtype=torch.int64)
        seeds = torch.full((b,), int(seed), dtype=torch.int64)
        self.losses = nn.ModuleDict()
        self.buffers_ = {}
        self.writers, self.samplers = {}, {}
        self.memory: dict[str, dict[str, Tensor]] = {}  # role -> entry -> the storage's tensor (no copy)
        self.target_updates = {}
        width = () if agents.observation == "table2" else (num_features(r),)
        obs_dtype = torch.int64 if agents.observation == "table2" else torch.float32
        for i, role in enumerate(ROLES):
            loss = DQNLoss(agents.actors[role], loss_function="l2", delay_value=True, double_dqn=double_dqn,
                           action_space="categorical", reduction="sum")  # fmt: skip
            loss.make_value_estimator(gamma=self.gamma)
            loss.loss_mask_key = "valid"
            self.losses[role] = loss
            self.target_updates[role] = SoftUpdate(loss, tau=tau)
            template = self._template(width, obs_dtype)
            buf, writer, sampler = group_replay_buffer(template, agents.groups, buffer_size, seeds, ids,
                                                       agents.groups_per_battle, stream=i, rows=agents.rows,
                                                       device=agents.device)  # fmt: skip
            self.buffers_[role], self.writers[role], self.samplers[role] = buf, writer, sampler
            rows = buf.storage._storage  # [G * buffer_size] TensorDict: the memory itself, for checkpoints
            self.memory[role] = {".".join(k) if isinstance(k, tuple) else k: v
                                 for k, v in rows.items(include_nested=True, leaves_only=True)}  # fmt: skip
            self.register_buffer(f"start_obs_{role}", torch.zeros(b, t, r, *width, dtype=obs_dtype))
            self.register_buffer(f"start_action_{role}", torch.zeros(b, t, r, dtype=torch.int64))
            self.register_buffer(f"start_turn_{role}", torch.zeros(b, t, r, dtype=torch.int64))
        self._setup(agents, lr)

    def _template(self, width: tuple[int, ...], obs_dtype: torch.dtype) -> TensorDict:
        """One transition with every entry the replay memory stores."""
        key = self.agents.key
        scalar = lambda dtype: torch.zeros((), dtype=dtype)  # noqa: E731
        data = {key: torch.zeros(width, dtype=obs_dtype), "action": scalar(torch.int64), "group": scalar(torch.int64),
                ("next", key): torch.zeros(width, dtype=obs_dtype), ("next", "reward"): torch.zeros(1),
                ("next", "reward_base"): torch.zeros(1), ("next", "done"): torch.zeros(1, dtype=torch.bool),
                ("next", "terminated"): torch.zeros(1, dtype=torch.bool)}  # fmt: skip
        if self.discount == "turn":
            data["steps_to_next_obs"] = torch.zeros(1, dtype=torch.int64)
        return TensorDict(data, batch_size=[])

    def named_networks(self):
        """``(role/weights.i | role/biases.i, [G, ...])`` the Q-networks' parameters."""
        for role in ROLES:
            for name, p in self.agents.actors[role].module[0].module[1].named_parameters():
                yield f"{role}/{name}", p

    def replay(self, role: str):
        """The role's ``TensorDictReplayBuffer``."""
        return self.buffers_[role]

    def remember_choices(self, tensordict: TensorDictBase) -> None:
        """Stores (observation, action, turn) where ``(role, "mask")`` is True at time t."""
        turn = tensordict.get("turn")[:, :, None]  # [B, 1, 1]
        for role in ROLES:
            mask = tensordict.get((role, "mask"))  # [B, T, R]
            obs = getattr(self, f"start_obs_{role}")
            wide = mask.view(*mask.shape, *([1] * (obs.dim() - 3)))
            obs.copy_(torch.where(wide, tensordict.get((role, self.agents.key)), obs))
            act = getattr(self, f"start_action_{role}")
            act.copy_(torch.where(mask, tensordict.get((role, "action")), act))
            start = getattr(self, f"start_turn_{role}")
            start.copy_(torch.where(mask, turn, start))

    def transitions(self, role: str, step_td: TensorDictBase, done: Tensor) -> TensorDict:
        """``[M]`` the transitions of the agents ``done [B, T, R]`` whose action completed at t + 1, on
        the networks' device (``learner.device``)."""
        g = step_td.get(("next", role))
        agent = done.reshape(-1).nonzero()[:, 0]  # [M] flat agent index
        key = self.agents.key
        flat = lambda x: x.reshape(-1, *x.shape[3:])[agent]  # noqa: E731  [B, T, R, ...] -> [M, ...]
        terminal = flat(g.get("terminal"))[:, None]  # [M, 1]
        data = {
            key: flat(getattr(self, f"start_obs_{role}")), "action": flat(getattr(self, f"start_action_{role}")),
            "group": self.agents.group_of(agent), ("next", key): flat(g.get(key)),
            ("next", "reward"): flat(g.get("reward")).to(torch.float32),
            ("next", "reward_base"): flat(g.get("reward_base", g.get("reward"))).to(torch.float32),
            ("next", "done"): terminal, ("next", "terminated"): terminal.clone(),
        }  # fmt: skip
        if self.discount == "turn":
            turn = step_td.get(("next", "turn"))[:, :, None].expand(done.shape)  # [B, T, R]
            data["steps_to_next_obs"] = (flat(turn) - flat(getattr(self, f"start_turn_{role}")))[:, None]
        return TensorDict(data, batch_size=[agent.numel()], device=self.agents.device)

    @torch.no_grad()
    def update(self, step_td: TensorDictBase, active: Tensor | None = None) -> None:
        """Remembers the choices at t, stores the transitions completed at t + 1, and learns every
        ``update_every`` turns after the first ``warmup``; ``active [B]``: the battles that still
        learn (None: all)."""
        self.remember_choices(step_td)
        for role, done in self.completed(step_td, active):
            self.replay(role).extend(self.transitions(role, step_td, done))
        self.calls += 1
        calls = int(self.calls)
        if calls >= self.warmup and calls % self.update_every == 0:
            with torch.enable_grad():
                for _ in range(self.updates):
                    self.gradient_step(active)

    def gradient_step(self, active: Tensor | None = None) -> None:
        """One Adam step of every network, on ``batch_size`` of its own transitions.

        Every parameter takes the step, also a network with nothing to learn from yet (its gradient
        is zero, so it does not move): Adam's step count, and with it its bias correction, is then
        the same for every network, whatever the other battles of the batch did. The networks of
        battles that no longer learn (``active``) keep their weights and Adam state exactly.
        """
        agents = self.agents
        battle = agents.group_battle  # [G]
        total = None
        for role in ROLES:
            ready = self.writers[role].held() > 0  # [G]
            if active is not None:
                ready = ready & active[battle]
            if not bool(ready.any()):
                continue
            k = self.batch_size
            sample = self.replay(role).sample(agents.groups * k).reshape(agents.groups, k)  # [G, K]
            sample.set("valid", ready[:, None].expand(agents.groups, k).clone().to(sample.device))
            loss = self.losses[role](sample).get("loss") / k  # the sum over networks of their mean losses
            self.stats[f"loss/{role}"] = float(loss.detach()) / int(ready.sum())
            total = loss if total is None else total + loss
        self.optimizer.zero_grad(set_to_none=False)
        if total is not None:
            total.backward()
        self.adam_step(active)
        for role in ROLES:
            self.target_updates[role].step()
