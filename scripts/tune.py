#!/usr/bin/env python
"""Search agent models, tactics and learner settings with Optuna: ``python scripts/tune.py [overrides]``.

Examples::

    python scripts/tune.py debug=fast tune.trials=4                 # a tiny study, seconds
    python scripts/tune.py tune=roles                               # 40 TPE trials over the 125 role compositions
    python scripts/tune.py tune=grid_roles experiment.rounds=500    # all 125 at once, as one batch
    python scripts/tune.py tune=tactics experiment=study2           # [A] tactics against the paper's Study II range
    python scripts/tune.py resume=true ...                          # continue a killed study (or add trials)
    python scripts/tune.py tune.storage=journal resume=true ... &   # several processes sharing one study
    python scripts/tune.py tune.storage=journal resume=true ...

The config is scripts/train.py's (the base every trial starts from) plus the ``tune`` group
(conf/tune: the space, objectives, sampler, trials). Results go to the run folder
(``outputs/tune-<preset>/seed<seed>``): ``study.db``, ``trials.csv``, ``best_overrides.txt``,
``history.png``, ``importances.png`` (and ``pareto.png``), ``rerun.csv`` and TensorBoard hparams
rows in ``tensorboard/``. Bad input exits with status 2 and one line on stderr.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from paltorch.cli import GROUPS, check_overrides
from paltorch.config import ConfigError
from paltorch.config_store import register_configs
from paltorch.tune.settings import TuneConfig

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="tuning")
def app(cfg: DictConfig) -> float | None:
    from hydra.core.hydra_config import HydraConfig

    from paltorch.tune.study import run_study

    overrides = list(HydraConfig.get().overrides.task)
    try:
        result = run_study(OmegaConf.to_object(cfg), overrides)
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    for row in result.best:
        numbers = "  ".join(f"{k} {row[k]:+.4f} ± {row[k + '_se']:.4f}" for k in cfg.tune.objectives)
        print(f"best trial {row['number']}: {numbers}")
    for row in result.rerun or []:
        print(f"re-run {row['entry']:>12}: team ED {row['team_ed']:+.4f} ± {row['team_ed_se']:.4f}  "
              f"win rate {row['win_rate']:.3f}  Welch vs {row['baseline']}: p = {row['welch_p']:.3g}   {row['overrides']}")  # fmt: skip
    print(
        f"{result.complete} trials in {result.run_dir} ({result.played_here} played here, {result.seconds:.1f} s); next:"
    )
    print(f"  cat {result.run_dir / 'best_overrides.txt'}")
    print(f"  tensorboard --logdir {result.run_dir / 'tensorboard'}")
    print(f"  optuna-dashboard {result.storage}   (pip install -e '.[tune]')")
    return None


def main() -> None:
    problem = check_overrides(sys.argv[1:], CONF_DIR, TuneConfig, (*GROUPS, "tune"))
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        sys.exit(2)
    register_configs(CONF_DIR, TuneConfig)
    app()


if __name__ == "__main__":
    main()
