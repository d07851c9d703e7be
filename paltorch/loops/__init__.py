"""The training loops of a PAL run behind one small interface (DESIGN §2a; ``training.loop``).

- ``torchrl``: ``BattleEnv`` with ``PersonalityReward``, ``EpsilonGreedyPolicy``,
  ``TabularQLearner`` and ``RoundRecorder``, one TorchRL step per turn: the public API and the
  reference semantics; it runs on every backend, and it is the loop to use with another learner.
- ``fused``: the same modules' arithmetic compiled into the numba engine
  (``paltorch.compiled.loop``), many turns per call: the fast implementation of exactly the
  ``torchrl`` loop (the same numbers, bit for bit), on ``arena.backend=numba`` only.

Both share the objects (env, policy, learner, recorder), so checkpoints hold the same things.
"""

from __future__ import annotations

LOOPS = ("fused", "torchrl")


def default_loop(backend: str) -> str:
    """``fused`` on the numba backend, ``torchrl`` on the others."""
    return "fused" if backend == "numba" else "torchrl"


def check_loop(loop: str | None, backend: str, learner: str = "tabular") -> str:
    """The loop to run (``loop``, or the default if None: ``fused`` for the tabular learner on numba,
    else ``torchrl``); ``ValueError`` naming ``training.loop`` for an unknown loop, or ``fused``
    on a backend without one or with a neural learner (its networks run in torch)."""
    if loop is None:
        return default_loop(backend) if learner == "tabular" else "torchrl"
    if loop not in LOOPS:
        raise ValueError(f"training.loop must be one of {list(LOOPS)} or null, got {loop!r}")
    if loop == "fused" and learner != "tabular":
        raise ValueError(
            f"training.loop=fused compiles the tabular learner into the engine; learner={learner} runs in "
            "training.loop=torchrl (or null)"
        )
    if loop == "fused" and backend != "numba":
        raise ValueError(
            f"training.loop=fused runs in the compiled engine only (arena.backend=numba), got arena.backend={backend}; "
            "use training.loop=torchrl"
        )
    return loop


def make_loop(loop: str, env, policy, learner, recorder, td):
    """The ``TrainingLoop`` named ``loop`` (already checked) over the run's objects; ``td``: the
    current TensorDict of the TorchRL loop (the fused loop keeps its state in the engine)."""
    if loop == "fused":  # imported here: numba only when it is used
        from paltorch.loops.fused_loop import FusedTrainingLoop

        return FusedTrainingLoop(env, policy, learner, recorder)
    from paltorch.loops.torchrl_loop import TorchRLTrainingLoop

    return TorchRLTrainingLoop(env, policy, learner, recorder, td)


__all__ = ["LOOPS", "check_loop", "default_loop", "make_loop"]
