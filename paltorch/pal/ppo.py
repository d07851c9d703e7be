"""Independent PPO of the PAL agents on TorchRL's own modules (``learner=ppo``).

Each role has an actor (a ``ProbabilisticActor``: categorical over ``GroupedMLP`` logits) and a
critic (a ``ValueOperator``), one network pair per replication and learning team (or robot,
``share``; ``paltorch.pal.networks.GroupLayout``), trained with TorchRL's ``ClipPPOLoss`` on
advantages from TorchRL's ``GAE``.

The env is semi-Markov: an agent decides only where its ``mask`` is True, and its action runs
until it completes. A PPO sample is therefore one **decision** (observation, action, its log
probability under the acting policy, the Eq. 3 reward over the action's window, the observation at
completion), never a turn in which the agent's action was still running: those turns are masked
out of the loss by construction. Every ``rollout_turns`` turns the decisions completed meanwhile
are laid out as one sequence per agent, ``[G, K, L]`` (network, its robot, decision), padded to the
longest; ``GAE`` runs along the last dim (``done`` cuts it at the last decision of the rollout and
at padding, ``terminated`` stops bootstrapping at a death or the decided round), then
``epochs`` full-batch Adam steps of ``ClipPPOLoss`` follow, the padding masked (``"valid"``).

**The personality is not normalised away**: advantages are not standardised
(``normalize_advantage=False``) and the critic's loss is the squared error, since a per-batch
standardisation divides out a multiplicative reward bonus and the Huber loss turns large errors into
their sign (``tests/pal/test_ppo.py`` shows two personalities giving different updates). The loss
is a sum over decisions divided by ``rollout_turns`` (a constant), so each network's gradient is
its own and replications stay independent, as in ``paltorch.pal.dqn``. The discount is per
decision (``discount: action``), as in Eq. 1.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torch import Tensor, nn
from torch.distributions import Categorical as CategoricalDistribution
from torchrl.data import Categorical
from torchrl.modules import ProbabilisticActor, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from paltorch.arena import rng
from paltorch.pal.networks import GroupLayout, observation_key, role_network
from paltorch.pal.neural import NeuralLearner
from paltorch.pal.personality import ROLES
from paltorch.pal.qtable import _LANES, NUM_ACTIONS
from paltorch.robots.features import num_features


class NeuralActorCritic(GroupLayout):
    """Per role an actor ``actors[role]`` (``ProbabilisticActor``, logits -> categorical) and a critic
    ``critics[role]`` (``ValueOperator``), over the networks of ``GroupLayout`` (see ``NeuralAgents``
    for the arguments)."""

    def __init__(self, num_battles: int, teams: int, robots_per_team: int, observation: str, share: str,
                 hidden: list[int], seed: int, battle_ids: Tensor, learning: Tensor | None = None) -> None:  # fmt: skip
        super().__init__(num_battles, teams, robots_per_team, share, learning)
        self.observation, self.key = observation, observation_key(observation)
        self.actors, self.critics = nn.ModuleDict(), nn.ModuleDict()
        for i, role in enumerate(ROLES):
            logits = role_network(
                observation, robots_per_team, hidden, NUM_ACTIONS[role], self, seed, battle_ids, 8 + i
            )
            self.actors[role] = ProbabilisticActor(
                TensorDictModule(logits, in_keys=[self.key], out_keys=["logits"]), in_keys=["logits"],
                spec=Categorical(NUM_ACTIONS[role]), distribution_class=CategoricalDistribution, return_log_prob=True,
            )  # fmt: skip
            value = role_network(observation, robots_per_team, hidden, 1, self, seed, battle_ids, 16 + i)
            self.critics[role] = ValueOperator(value, in_keys=[self.key])

    def logits(self, role: str, obs: Tensor) -> Tensor:
        """``obs [B, T, R, ...] -> [B, T, R, A]`` every agent's action logits (0 where no team learns)."""
        module = self.actors[role].module[0].module  # the Sequential inside the actor's TensorDictModule
        return self.ungrouped(module(self.grouped(obs).to(self.device)))


class NeuralSamplingPolicy(TensorDictModuleBase):
    """Samples every choosing agent's action from its actor's categorical distribution, by inverting
    its CDF at a uniform of the battles' EXPLORATION streams (the lanes of ``EpsilonGreedyPolicy``),
    so a battle's choices do not depend on the batch; writes ``(role, "action")`` and
    ``(role, "action_log_prob")`` (the latter read by ``PPOLearner`` at the decision)."""

    def __init__(self, agents: NeuralActorCritic, seed: int = 0, battle_ids: Tensor | None = None) -> None:
        super().__init__()
        self.agents = agents
        self.in_keys = [(r, k) for r in ROLES for k in (agents.key, "mask")]
        self.out_keys = [(r, k) for r in ROLES for k in ("action", "action_log_prob")]
        b = agents.num_battles
        self.register_buffer("seed", torch.full((b,), int(seed), dtype=torch.int64))
        ids = torch.arange(b) if battle_ids is None else torch.as_tensor(battle_ids, dtype=torch.int64)
        self.register_buffer("battle_ids", ids)
        self.register_buffer("calls", torch.zeros(b, dtype=torch.int64))  # [B] turns played

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        for i, role in enumerate(ROLES):
            obs = tensordict.get((role, self.agents.key))  # [B, T, R(, F)]
            mask = tensordict.get((role, "mask"))  # [B, T, R]
            held = tensordict.get((role, "running_action"), None)
            action = torch.zeros(mask.shape, dtype=torch.int64) if held is None else held.clone()
            log_prob = torch.zeros(mask.shape, dtype=torch.float32)
            chooser = mask.reshape(-1).nonzero()[:, 0]  # [M]
            if chooser.numel():
                t, r = mask.shape[-2:]
                battle, agent_in_battle = chooser // (t * r), chooser % (t * r)
                n = NUM_ACTIONS[role]
                logp = torch.log_softmax(self.agents.logits(role, obs).reshape(-1, n)[chooser], -1)  # [M, A]
                lanes = (i * t * r + agent_in_battle)[:, None] * _LANES + torch.arange(1)
                u = rng.uniform(
                    self.seed, self.battle_ids, rng.EXPLORATION, self.calls, lanes, torch.float64, rows=battle
                )[:, 0]  # fmt: skip  [M]
                cdf = logp.to(torch.float64).exp().cumsum(-1)  # [M, A]
                chosen = (u[:, None] >= cdf).sum(-1).clamp(max=n - 1)  # inverse CDF
                action.view(-1).index_copy_(0, chooser, chosen)
                log_prob.view(-1).index_copy_(0, chooser, logp.gather(-1, chosen[:, None])[:, 0])
            tensordict.set((role, "action"), action)
            tensordict.set((role, "action_log_prob"), log_prob)
        self.calls += 1
        return tensordict


class PPOLearner(NeuralLearner):
    """Rollouts of decisions, GAE and ``ClipPPOLoss`` updates of the three roles (module docstring).

    ``update(step_td, active)`` has ``TabularQLearner.update``'s contract.

    Args:
        agents: the actor-critic networks (shared with the policy). gamma: discount per decision.
        lr: Adam's step. rollout_turns: turns per rollout. epochs: gradient steps per rollout.
        clip_epsilon: PPO's ratio clip. gae_lambda: GAE's lambda. entropy_coef: the entropy bonus's
            weight. critic_coef: the critic loss's weight.
    """

    def __init__(self, agents: NeuralActorCritic, gamma: float = 0.9, lr: float = 3e-4, rollout_turns: int = 128,
                 epochs: int = 4, clip_epsilon: float = 0.2, gae_lambda: float = 0.95, entropy_coef: float = 0.01,
                 critic_coef: float = 0.5) -> None:  # fmt: skip
        super().__init__()
        self.agents, self.gamma = agents, float(gamma)
        self.rollout_turns, self.epochs = int(rollout_turns), int(epochs)
        b, t, r = agents.num_battles, agents.teams, agents.robots_per_team
        width = () if agents.observation == "table2" else (num_features(r),)
        self.obs_dtype = torch.int64 if agents.observation == "table2" else torch.float32
        self.losses = nn.ModuleDict()
        for role in ROLES:
            loss = ClipPPOLoss(agents.actors[role], agents.critics[role], clip_epsilon=clip_epsilon,
                               entropy_coeff=entropy_coef, critic_coeff=critic_coef, loss_critic_type="l2",
                               normalize_advantage=False, reduction="sum")  # fmt: skip
            loss.loss_mask_key = "valid"
            self.losses[role] = loss
            self.register_buffer(f"start_obs_{role}", torch.zeros(b, t, r, *width, dtype=self.obs_dtype))
            self.register_buffer(f"start_action_{role}", torch.zeros(b, t, r, dtype=torch.int64))
            self.register_buffer(f"start_log_prob_{role}", torch.zeros(b, t, r, dtype=torch.float32))
        self.estimators = {
            role: GAE(gamma=self.gamma, lmbda=gae_lambda, value_network=agents.critics[role], time_dim=-1)
            for role in ROLES
        }
        self._setup(agents, lr)
        self.rollout: dict[str, list[TensorDict]] = {role: [] for role in ROLES}  # this rollout's decisions

    def remember_choices(self, tensordict: TensorDictBase) -> None:
        """Stores (observation, action, log probability) where ``(role, "mask")`` is True at time t."""
        for role in ROLES:
            mask = tensordict.get((role, "mask"))  # [B, T, R]
            obs = getattr(self, f"start_obs_{role}")
            wide = mask.view(*mask.shape, *([1] * (obs.dim() - 3)))
            obs.copy_(torch.where(wide, tensordict.get((role, self.agents.key)), obs))
            for name, key in (("start_action", "action"), ("start_log_prob", "action_log_prob")):
                buf = getattr(self, f"{name}_{role}")
                buf.copy_(torch.where(mask, tensordict.get((role, key)), buf))

    def decisions(self, role: str, step_td: TensorDictBase, done: Tensor) -> TensorDict:
        """``[M]`` the decisions of the agents ``done [B, T, R]`` whose action completed at t + 1."""
        g = step_td.get(("next", role))
        agent = done.reshape(-1).nonzero()[:, 0]  # [M]
        key = self.agents.key
        flat = lambda x: x.reshape(-1, *x.shape[3:])[agent]  # noqa: E731  [B, T, R, ...] -> [M, ...]
        terminal = flat(g.get("terminal"))[:, None]
        return TensorDict({
            key: flat(getattr(self, f"start_obs_{role}")), "action": flat(getattr(self, f"start_action_{role}")),
            "action_log_prob": flat(getattr(self, f"start_log_prob_{role}")), "agent": agent,
            ("next", key): flat(g.get(key)), ("next", "reward"): flat(g.get("reward")).to(torch.float32),
            ("next", "terminated"): terminal,
        }, batch_size=[agent.numel()])  # fmt: skip

    @torch.no_grad()
    def update(self, step_td: TensorDictBase, active: Tensor | None = None) -> None:
        """Remembers the choices at t, keeps the decisions completed at t + 1, and learns at the end of
        each rollout; ``active [B]``: the battles that still learn (None: all)."""
        self.remember_choices(step_td)
        for role, done in self.completed(step_td, active):
            self.rollout[role].append(self.decisions(role, step_td, done))
        self.calls += 1
        if int(self.calls) % self.rollout_turns == 0:
            with torch.enable_grad():
                self.learn(active)

    def sequences(self, role: str) -> TensorDict:
        """``[G, K, L]`` this rollout's decisions of every agent in order, padded (``valid`` False);
        ``done`` ends each agent's sequence at its last decision."""
        agents = self.agents
        data = torch.cat(self.rollout[role]) if self.rollout[role] else None
        k = agents.per_group
        if data is None:
            return None
        agent = data.get("agent")  # [M], in time order
        row = agents.group_of(agent) * k + agent % k  # [M] (network, robot) of each decision
        order = torch.argsort(row, stable=True)
        counts = torch.bincount(row, minlength=agents.groups * k)  # [G K]
        first = torch.cumsum(counts, 0) - counts
        rank = torch.empty_like(row)
        rank[order] = torch.arange(row.numel()) - first[row[order]]  # [M] its position in the agent's sequence
        length = int(counts.max())
        padded = data.exclude("agent").new_zeros(agents.groups * k, length)  # [G K, L]
        padded[row, rank] = data.exclude("agent")
        valid = torch.zeros(agents.groups * k, length, dtype=torch.bool)
        valid[row, rank] = True
        last = torch.zeros_like(valid)
        last[row, rank] = rank == counts[row] - 1  # the agent's last decision of this rollout
        terminated = padded.get(("next", "terminated"))[..., 0] | ~valid
        padded.set(("next", "terminated"), terminated[..., None])
        padded.set(("next", "done"), (terminated | last)[..., None])
        padded.set("valid", valid)
        return padded.reshape(agents.groups, k, length)

    def learn(self, active: Tensor | None = None) -> None:
        """GAE over this rollout's sequences, then ``epochs`` Adam steps of every role's ``ClipPPOLoss``."""
        agents = self.agents
        battle = agents.group_battle
        data = {}
        for role in ROLES:
            seq = self.sequences(role)
            if seq is None:
                continue
            if active is not None:
                seq.set("valid", seq.get("valid") & active[battle][:, None, None])
            seq = seq.to(agents.device)
            with torch.no_grad():
                self.estimators[role](seq)
            data[role] = seq
        self.rollout = {role: [] for role in ROLES}
        if not data:
            return
        for _ in range(self.epochs):
            total = None
            for role, seq in data.items():
                out = self.losses[role](seq)
                loss = (out["loss_objective"] + out["loss_critic"] + out["loss_entropy"]) / self.rollout_turns
                self.stats[f"loss/{role}"] = float(loss.detach())
                total = loss if total is None else total + loss
            self.optimizer.zero_grad(set_to_none=False)
            total.backward()
            self.adam_step(active)

    def extra_state(self) -> dict:
        """The decisions of the rollout under way, as plain data for the run's checkpoint (their
        number varies, so they are not among the fixed-shape tensors ``paltorch.state`` walks)."""
        return {role: torch.cat(parts).to_dict() for role, parts in self.rollout.items() if parts}

    def load_extra_state(self, state: dict) -> None:
        """The rollout under way from ``extra_state``'s form."""
        self.rollout = {role: [] for role in ROLES}
        for role, data in state.items():
            td = TensorDict(data)
            self.rollout[role] = [td.auto_batch_size_(batch_dims=1)]

    def named_networks(self):
        """``(role/actor/... | role/critic/..., [G, ...])`` the actors' and critics' parameters."""
        for role in ROLES:
            for part, module in (("actor", self.agents.actors[role]), ("critic", self.agents.critics[role])):
                for name, p in module.named_parameters():
                    yield f"{role}/{part}/{name}", p
