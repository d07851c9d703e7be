"""TorchRL environments over the batched arena."""

from paltorch.envs.battle_env import OPPONENTS, BattleEnv

__all__ = ["BattleEnv", "OPPONENTS"]
