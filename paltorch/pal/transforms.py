"""``PersonalityReward``: the Eq. 3 MBTI reward adjustment as a TorchRL ``Transform``.

``r_adj = r_base * (1 + A . tally[action])`` for the action that completed (the env's
``running_action``, else the step's ``action``), per role, with the
personality ``A`` of the agent's battle, team and robot (DESIGN §3.5) and the tallies of the
information model (Tables 3-5 by default). The base reward is kept as
``(role, "reward_base")`` for logging; ``(role, "reward")`` becomes the adjusted one. A personality
of ``none`` is the identity (its factor is exactly 1). ``adjustment`` picks how a negative base
reward is treated (``paltorch.pal.personality.ADJUSTMENTS``; ``scale``, the paper's, multiplies it too).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import torch
from tensordict import TensorDictBase
from torch import Tensor
from torchrl.envs import Transform

from paltorch.pal.personality import ROLES, loss_factors, reward_factors


class PersonalityReward(Transform):
    """Scales each role's reward by its agent's Eq. 3 factor.

    Args:
        personalities: role -> ``B`` rows of ``T`` personality specs (battle, team): a name, a
            vector ``[A_S, A_N, A_T, A_F]`` or a list of ``robots_per_team`` of these (one per
            robot); see ``paltorch.pal.personality.reward_factors``.
        dtype: dtype of the factors (the env's reward dtype).
        adjustment: ``scale`` (Eq. 3 as printed), ``gains`` or ``bonus``: the factor of a negative
            base reward (``loss_factors``).
        robots_per_team: ``R``. tallies: role -> one ``[S, N, T, F]`` row per action (default:
            Tables 3-5). catalog: personality name -> vector (default: the paper's five).
    """

    def __init__(
        self,
        personalities: Mapping[str, Sequence[Sequence]],
        dtype: torch.dtype = torch.float64,
        adjustment: str = "scale",
        robots_per_team: int = 5,
        tallies: Mapping | None = None,
        catalog: Mapping | None = None,
    ) -> None:
        super().__init__(in_keys=[(r, "reward") for r in ROLES], out_keys=[(r, "reward") for r in ROLES])
        factors = reward_factors(personalities, dtype, None, robots_per_team, tallies, catalog)
        for role, factor in factors.items():
            self.register_buffer(f"factor_{role}", factor)  # [B, T, R, A] for base rewards >= 0
        self._set_adjustment(adjustment, factors)

    def _set_adjustment(self, adjustment: str, factors: Mapping[str, Tensor]) -> None:
        self.adjustment = adjustment
        for role, factor in loss_factors(factors, adjustment).items():  # derived: not in the state dict
            self.register_buffer(f"loss_factor_{role}", factor, persistent=False)  # [B, T, R, A] for rewards < 0

    def __setstate__(self, state: dict) -> None:
        super().__setstate__(state)
        if "adjustment" not in self.__dict__:  # pickled before reward_adjustment existed: the paper's Eq. 3
            self._set_adjustment("scale", {r: getattr(self, f"factor_{r}") for r in ROLES})

    def factor(self, role: str, action: Tensor, which: str = "factor") -> Tensor:
        """``action [B, ..., T, R] -> [B, ..., T, R]`` Eq. 3 factor of each agent's action
        (``which="loss_factor"``: the factor of a negative base reward)."""
        f = getattr(self, f"{which}_{role}")  # [B, T, R, A]
        b, t, r, a = f.shape
        extra = action.dim() - 3  # time dims of offline data
        f = f.view(b, *([1] * extra), t, r, a).expand(*action.shape, a)
        return torch.gather(f, -1, action[..., None].clamp(min=0)).squeeze(-1)

    def _adjust(self, action_td: TensorDictBase, reward_td: TensorDictBase) -> TensorDictBase:
        for role in ROLES:
            base = reward_td.get((role, "reward_base"), None)
            if base is None:
                base = reward_td.get((role, "reward"))
                reward_td.set((role, "reward_base"), base)
            action = reward_td.get((role, "running_action"), None)  # the action that completed
            if action is None:
                action = action_td.get((role, "action"))
            factor = self.factor(role, action)[..., None].to(base.dtype)  # [B, ..., T, R, 1]
            if self.adjustment != "scale":
                loss = self.factor(role, action, "loss_factor")[..., None].to(base.dtype)
                factor = torch.where(base < 0, loss, factor)
            reward_td.set((role, "reward"), base * factor)
        return reward_td

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        """In ``TransformedEnv``: the action is in ``tensordict`` (t), the reward in ``next_tensordict``."""
        return self._adjust(tensordict, next_tensordict)

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return next_tensordict  # the action is not visible here (torchrl-facts §4); see _step

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return tensordict_reset

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Offline data (a stored rollout): adjusts ``("next", role, "reward")`` from the base reward,
        so applying it twice gives the same result."""
        self._adjust(tensordict, tensordict.get("next"))
        return tensordict

    def transform_reward_spec(self, reward_spec):
        for role in ROLES:
            reward_spec[role, "reward_base"] = reward_spec[role, "reward"].clone()
        return reward_spec
