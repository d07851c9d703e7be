"""``TabularQLoss``: Eq. 1 as a TorchRL ``LossModule`` (the test oracle of the in-place update).

``loss = sum over completed agents of 0.5 * (target - Q(s, a))**2`` with the target
``r + gamma * max_a' Q(s', a') * (1 - terminal)`` held fixed (no gradient). Its gradient with
respect to ``Q(s, a)`` is ``-(target - Q(s, a))``, so one SGD step at ``lr = alpha`` is the tabular
update (to float rounding; torchrl-facts §3.3). TorchRL's ``DQNLoss`` is not used: its l2 loss
lacks the 0.5 and it brings a target network.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.objectives import LossModule

from paltorch.pal.personality import ROLES
from paltorch.pal.qtable import QTables


class TabularQLoss(LossModule):
    """Squared TD error of the completed transitions in ``TabularQLearner.transitions`` data."""

    def __init__(self, tables: QTables, gamma: float = 0.9):
        super().__init__()
        self.tables = tables
        self.gamma = float(gamma)

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        losses = {}
        for role in ROLES:
            s, a = tensordict.get((role, "state")), tensordict.get((role, "action"))
            nxt = tensordict.get(("next", role))
            q_sa = torch.gather(self.tables.values(role, s), -1, a[..., None]).squeeze(-1)  # [B, T, R]
            with torch.no_grad():
                bootstrap = self.tables.values(role, nxt.get("observation")).amax(-1)
                target = nxt.get("reward")[..., 0] + self.gamma * torch.where(nxt.get("terminal"), 0.0, bootstrap)
            err = torch.where(nxt.get("completed"), target - q_sa, 0.0)
            losses[f"loss_{role}"] = 0.5 * (err * err).sum()
        return TensorDict(losses, batch_size=[])
