"""``training.loop=fused``: the compiled loop (``paltorch.compiled.loop``) in calls of about
``seconds`` each, so that signals, checkpoints and the progress bar are served between them."""

from __future__ import annotations

import time

from paltorch.compiled.loop import FusedLoop

_FIRST_TURNS = 8  # turns per battle of the first call (it may compile the kernel)
_MAX_TURNS = 4096  # turns per battle of one call, at most


class FusedTrainingLoop:
    """``FusedLoop`` with calls sized to take about ``seconds`` of wall time each (see
    ``TorchRLTrainingLoop`` for the arguments; the env must be ``BattleEnv(backend="numba")``)."""

    name = "fused"

    def __init__(self, env, policy, learner, recorder, seconds: float = 0.5) -> None:
        self.recorder = recorder
        self.fused = FusedLoop(env, policy, learner, recorder)
        self.seconds = float(seconds)
        self._turns = min(_FIRST_TURNS, _MAX_TURNS)

    def play(self) -> tuple[int, bool]:
        """Up to ``self._turns`` turns of every unfinished battle; returns (battle-turns, whether a round ended)."""
        before = int(self.recorder.done_rounds.sum())
        t0 = time.perf_counter()
        played = self.fused.play(self._turns)
        dt = time.perf_counter() - t0
        if played and dt > 0:  # next call: about self.seconds (a battle-turn costs about dt / played)
            active = max(1, int(self.recorder.active.sum()))
            self._turns = int(min(_MAX_TURNS, max(1.0, self.seconds * played / dt / active)))
        return played, int(self.recorder.done_rounds.sum()) > before

    def checkpoint_td(self):
        """The fused loop keeps its state in the engine's buffers and the modules: nothing else."""
        return None
