"""``training.loop=fused``: the compiled loop of ``paltorch.compiled.loop`` driven from Python.

``FusedLoop`` binds the kernel to a run's objects (zero-copy views of their tensors) and advances
every battle by a number of turns per call; ``FusedTrainingLoop`` sizes the calls to about
``seconds`` of wall time each, so that signals, checkpoints and the progress bar are served
between them.
"""

from __future__ import annotations

import time

import numpy as np
import torch

from paltorch.compiled.arena.jit import over_battles
from paltorch.compiled.learner import learn_arrays, record_arrays
from paltorch.compiled.loop import LoopSettings, _play_range

_FIRST_TURNS = 8  # turns per battle of the first call (it may compile the kernel)
_MAX_TURNS = 4096  # turns per battle of one call, at most


class FusedLoop:
    """The fused loop over a ``TransformedEnv(BattleEnv(backend="numba"), PersonalityReward)``, an
    ``EpsilonGreedyPolicy``, a ``TabularQLearner`` and a ``RoundRecorder`` (``paltorch.compiled.loop``).

    The env must have been reset (its ``CompiledBattles`` exists); the objects keep their roles
    (checkpoints pickle them as for the TorchRL loop).
    """

    def __init__(self, env, policy, learner, recorder) -> None:
        base = env.base_env
        if base.backend != "numba" or base._compiled is None:
            raise ValueError("the fused loop needs a reset BattleEnv(backend='numba')")
        self.env, self.policy, self.learner, self.recorder = env, policy, learner, recorder
        self.compiled = base._compiled
        transform = env.transform
        self.lrn = learn_arrays(policy, transform, learner)
        self.rec = record_arrays(recorder)
        b = base.num_battles
        self._keys = np.zeros((b, 8), np.float64)  # [B, L] the policy's uniforms of one agent
        self._played = np.zeros(b, np.int64)  # [B] turns of the last call
        self._alpha, self._gamma = float(learner.alpha), float(learner.gamma)
        self._epsilon = float(policy.epsilon)
        self._rounds = np.int64(recorder.rounds)

    def play(self, turns: int) -> int:
        """Advances every unfinished battle by up to ``turns`` turns; returns the battle-turns played."""
        c = self.compiled
        done_before = self.recorder.done_rounds.clone()
        cfg = LoopSettings(self._alpha, self._gamma, self._epsilon, self._rounds, np.int64(turns))
        over_battles(_play_range, c.st.x.shape[0], c.st, c.cmd, c.ev, c.scratch, c.pal, c.per, c.sam, c.nxt, c.rep,
                     c.tac, c.env, c.max_round_turns, c._positions, self.lrn, self.rec, cfg, self._keys,
                     self._played)  # fmt: skip
        self._team_ed(done_before)
        return int(self._played.sum())

    def _team_ed(self, done_before: torch.Tensor) -> None:
        """The team EDs of the rounds recorded by the last call: torch's mean over each team's robots
        (as ``RoundRecorder.end_rounds``), so that both loops give the same bits."""
        rec = self.recorder
        lo, hi = int(done_before.min()), int(rec.done_rounds.max())
        if hi <= lo:
            return
        b, rounds, n = rec.robot_ed.shape
        ed = rec.robot_ed[:, lo:hi].reshape(b, hi - lo, rec.teams, rec.robots_per_team).mean(-1)  # [B, k, T]
        col = torch.arange(lo, hi)[None, :]  # [1, k]
        new = (col >= done_before[:, None]) & (col < rec.done_rounds[:, None])  # [B, k]
        rec.team_ed[:, lo:hi] = torch.where(new[..., None], ed, rec.team_ed[:, lo:hi])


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
