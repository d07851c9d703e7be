"""Registers the config schemas with Hydra's ConfigStore (the one module of paltorch that imports hydra).

``scripts/train.py`` calls ``register_configs(CONF_DIR)`` before ``@hydra.main`` runs, so that
``conf/config.yaml``'s ``train_schema`` default types every key: a wrong key or a value of the wrong
type fails at compose time, naming the key. It also makes the personality files of
``conf/personality/`` the catalog of named personalities (``personalities``), offers each of them to
the role groups (``commander=<name>`` works once ``conf/personality/<name>.yaml`` exists), and
registers the ``case_name`` resolver that names a run folder after its case (``run_name``).
"""

from __future__ import annotations

from pathlib import Path

ROLE_GROUPS = ("commander", "driver", "gunner")


def personality_files(conf_dir: str | Path) -> dict[str, list[float]]:
    """name -> ``A`` of every ``conf_dir/personality/*.yaml`` (the file's stem is the name)."""
    from omegaconf import OmegaConf

    out = {}
    for path in sorted((Path(conf_dir) / "personality").glob("*.yaml")):
        node = OmegaConf.load(path)
        out[path.stem] = list(node.get("A") or [])
    return out


def case_name(*, _root_) -> str:
    """The ``case_name`` resolver: the name of the case composed from the root config (its
    ``opponent``, ``commander``, ``driver``, ``gunner`` and ``personalities``; a neural learner and
    its observation follow, e.g. ``static-C_FN-D_none-G_none-dqn-features``); ``invalid`` when the
    config does not validate (``paltorch.config.validate`` then stops the run with the reason)."""
    from omegaconf import OmegaConf

    from paltorch.config import OpponentSettings, RoleSettings, TrainConfig
    from paltorch.pal.models import resolve_spec

    try:
        values = {key: OmegaConf.to_container(_root_[key], resolve=True) for key in ("opponent", *ROLE_GROUPS)}
        cfg = TrainConfig(
            personalities=OmegaConf.to_container(_root_["personalities"], resolve=True),
            opponent=OpponentSettings(**values["opponent"]),
            **{role: RoleSettings(**values[role]) for role in ROLE_GROUPS},
        )
        case, catalog = cfg.single_case(), cfg.catalog()
        robots = int(_root_["arena"]["robots_per_team"])
        for team in (0, 1):
            for role, spec in case.specs(team).items():
                resolve_spec(role, spec, robots, catalog)
        learner = str(_root_["learner"]["name"])
        observation = str(_root_["env"]["observation"])
        suffix = "" if learner == "tabular" else f"-{learner}" + ("" if observation == "table2" else f"-{observation}")
        return case.name + suffix
    except Exception:  # noqa: BLE001  (validate() reports the problem in one line)
        return "invalid"


def register_configs(conf_dir: str | Path | None = None, schema: type | None = None) -> None:
    """The schema (``schema``, default ``TrainConfig``; ``scripts/tune.py`` gives ``TuneConfig``), with
    ``conf_dir``'s personality files as the catalog, the role options of personality files that
    have no role file, and the ``case_name`` resolver."""
    from hydra.core.config_store import ConfigStore
    from omegaconf import OmegaConf

    from paltorch.config import TrainConfig
    from paltorch.pal.models import paper_catalog

    catalog = {k: list(v) for k, v in paper_catalog().items()}
    store = ConfigStore.instance()
    if conf_dir is not None:
        files = personality_files(conf_dir)
        catalog.update(files)
        for role in ROLE_GROUPS:
            for name in files:
                if not (Path(conf_dir) / role / f"{name}.yaml").is_file():
                    store.store(group=role, name=name, node={"defaults": [f"/personality/{name}@_here_", "_self_"],
                                                              "robots": None})  # fmt: skip
    store.store(name="train_schema", node=(schema or TrainConfig)(personalities=catalog))
    if not OmegaConf.has_resolver("case_name"):
        OmegaConf.register_new_resolver("case_name", case_name)
