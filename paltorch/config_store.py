"""Registers the config schemas with Hydra's ConfigStore (the one module of paltorch that imports hydra).

``scripts/train.py`` calls ``register_configs()`` before ``@hydra.main`` runs, so that
``conf/config.yaml``'s ``train_schema`` default types every key: a wrong key or a value of the wrong
type fails at compose time, naming the key.
"""

from __future__ import annotations


def register_configs() -> None:
    from hydra.core.config_store import ConfigStore

    from paltorch.config import TrainConfig

    ConfigStore.instance().store(name="train_schema", node=TrainConfig)
