"""``training.loop=torchrl``: one TorchRL step per call (the loop of torchrl-facts §5)."""

from __future__ import annotations

import torch


class TorchRLTrainingLoop:
    """``policy -> count_choices -> env.step_and_maybe_reset -> learner.update -> end_rounds``.

    Args:
        env: ``TransformedEnv(BattleEnv, PersonalityReward)``. policy: ``EpsilonGreedyPolicy``.
        learner: ``TabularQLearner``. recorder: ``RoundRecorder``. td: the env's current output.
    """

    name = "torchrl"

    def __init__(self, env, policy, learner, recorder, td) -> None:
        self.env, self.policy, self.learner, self.recorder, self.td = env, policy, learner, recorder, td
        self._active = recorder.active  # [B] changes only when rounds end
        self._b = env.batch_size[0]

    def play(self) -> tuple[int, bool]:
        """One turn of every battle; returns (battle-turns played, whether a recorded round ended)."""
        with torch.no_grad():
            self.policy(self.td)
            self.recorder.count_choices(self.td)
            out, self.td = self.env.step_and_maybe_reset(self.td)
            self.learner.update(out, self._active)
            ended = bool(self.recorder.end_rounds(out.get("next")).any())
        if ended:
            self._active = self.recorder.active
        return self._b, ended

    def checkpoint_td(self):
        """What the checkpoint keeps of the loop: the env's current output."""
        return self.td
