"""What the neural learners (``paltorch.pal.dqn``, ``paltorch.pal.ppo``) share.

- ``NeuralLearner``: their Adam, with its state created up front so that a checkpoint loads into a
  fresh learner in place (``paltorch.state``); the completed actions of a step (with the rewards
  logged for TensorBoard); and an Adam step that leaves the networks of finished battles exactly as
  they are, so that a battle ends as it would alone.
- ``RewardLog``: the Eq. 2 base and Eq. 3 adjusted rewards of team 0's completed actions.
"""

from __future__ import annotations

from collections.abc import Iterator

import torch
from tensordict import TensorDictBase
from torch import Tensor, nn

from paltorch.pal.personality import ROLES


class NeuralLearner(nn.Module):
    """The base of ``DQNLearner`` and ``PPOLearner``: call ``_setup(agents, lr)`` in ``__init__``."""

    def _setup(self, agents, lr: float) -> None:
        self.params = [p for p in agents.parameters() if p.requires_grad]
        self.optimizer = torch.optim.Adam(self.params, lr=float(lr), fused=True)  # one fused kernel per parameter
        self.optimizer_state = _eager_adam_state(self.optimizer)  # [per parameter] {step, exp_avg, exp_avg_sq}
        self.register_buffer("calls", torch.zeros((), dtype=torch.int64))  # turns seen
        self.register_buffer("gradient_steps", torch.zeros((), dtype=torch.int64))
        self.rewards = RewardLog(agents.num_battles)  # base and adjusted rewards of the completed actions
        self.stats = {f"loss/{role}": 0.0 for role in ROLES}  # the last gradient step's losses

    def completed(self, step_td: TensorDictBase, active: Tensor | None) -> Iterator[tuple[str, Tensor]]:
        """``(role, done [B, T, R])`` for each role with an action completed at t + 1 in a battle that
        still learns (``active [B]``, None: all); every role's rewards go to ``rewards`` first."""
        for role in ROLES:
            done = step_td.get(("next", role, "completed"))  # [B, T, R]
            if active is not None:
                done = done & active[:, None, None]
            self.rewards.add(role, step_td.get(("next", role)), done)
            if bool(done.any()):
                yield role, done

    def adam_step(self, active: Tensor | None) -> None:
        """``optimizer.step()``; the networks of battles that no longer learn (``active [B]``) keep
        their weights and Adam moments exactly."""
        battle = self.agents.group_battle  # [G]
        frozen = None if active is None or bool(active.all()) else (~active[battle]).to(self.agents.device)  # [G] kept
        kept = None if frozen is None else [(t, t[frozen].clone()) for t in self._group_tensors()]
        self.optimizer.step()
        if kept is not None:
            for t, old in kept:
                t[frozen] = old
        self.gradient_steps += 1

    def named_networks(self) -> Iterator[tuple[str, nn.Parameter]]:
        """``(key, [G, ...] parameter)`` of every network, under ``networks.pt``'s keys (subclasses)."""
        raise NotImplementedError

    def case_networks(self, battles: slice) -> dict[str, Tensor]:
        """key -> ``[networks of these battles, ...]`` the parameters of the battles ``battles`` (a
        case's replications, or one battle per case for a replay), for ``networks.pt``."""
        battle = self.agents.group_battle
        rows = (battle >= battles.start) & (battle < battles.stop)  # [G]
        return {key: p.detach()[rows.to(p.device)].cpu() for key, p in self.named_networks()}

    @torch.no_grad()
    def load_networks(self, networks: dict[str, Tensor]) -> None:
        """Copies ``case_networks``' form (every network of this learner, in its order) into the
        networks; a missing key or a shape that differs is a ``ValueError`` naming it."""
        for key, p in self.named_networks():
            if key not in networks:
                raise ValueError(f"networks: no {key!r} (has {sorted(networks)[:4]}...)")
            source = networks[key]
            if tuple(source.shape) != tuple(p.shape):
                raise ValueError(f"networks[{key!r}] must have shape {tuple(p.shape)}, got {tuple(source.shape)}")
            p.copy_(source.to(device=p.device, dtype=p.dtype))

    def _group_tensors(self) -> list[Tensor]:
        """Every tensor with one row per network: the parameters and their Adam moments (``[G, ...]``)."""
        out = [p.data for p in self.params]
        for state in self.optimizer_state:
            out += [state["exp_avg"], state["exp_avg_sq"]]
        return out


class RewardLog(nn.Module):
    """Per battle and role, the sums of the Eq. 2 base rewards and of the Eq. 3 adjusted rewards of
    team 0's completed actions since the last ``take`` (TensorBoard's ``reward/base/<role>`` and
    ``reward/adjusted/<role>``: a personality's bonus, seen beside the reward it scales)."""

    def __init__(self, num_battles: int) -> None:
        super().__init__()
        for role in ROLES:
            for name in ("base", "adjusted", "count"):
                self.register_buffer(f"{name}_{role}", torch.zeros(num_battles, dtype=torch.float64))  # [B]

    def add(self, role: str, group_td, done: Tensor) -> None:
        """Adds the rewards of team 0's agents whose action completed (``done [B, T, R]``)."""
        team0 = done[:, 0].to(torch.float64)  # [B, R]
        base = group_td.get("reward_base", group_td.get("reward"))[:, 0, :, 0].to(torch.float64)  # [B, R]
        adjusted = group_td.get("reward")[:, 0, :, 0].to(torch.float64)
        getattr(self, f"base_{role}").add_((base * team0).sum(-1))
        getattr(self, f"adjusted_{role}").add_((adjusted * team0).sum(-1))
        getattr(self, f"count_{role}").add_(team0.sum(-1))

    def take(self, battles: slice) -> dict[str, float]:
        """``reward/base/<role>`` and ``reward/adjusted/<role>``: mean reward of a completed action of
        the battles ``battles`` since the last call (roles without one are left out); then resets them."""
        out = {}
        for role in ROLES:
            count = getattr(self, f"count_{role}")[battles]
            n = float(count.sum())
            for name in ("base", "adjusted"):
                sums = getattr(self, f"{name}_{role}")[battles]
                if n > 0:
                    out[f"reward/{name}/{role}"] = float(sums.sum()) / n
                sums.zero_()
            count.zero_()
        return out


def _eager_adam_state(optimizer: torch.optim.Adam) -> list[dict[str, Tensor]]:
    """Adam's per-parameter state, created now as Adam would at its first step (zeros, step 0), so
    that a checkpoint can be loaded into a fresh learner in place (``paltorch.state``)."""
    out = []
    for group in optimizer.param_groups:
        for p in group["params"]:
            state = optimizer.state[p]
            # fused Adam keeps its step count on the parameter's device
            state["step"] = torch.zeros((), dtype=torch.float32, device=p.device)
            state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            out.append(state)
    return out
