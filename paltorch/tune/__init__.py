"""Search over agent models, tactics and learner settings (Optuna), played as battles of one batch.

    from paltorch.tune import TuneConfig, run_study
    result = run_study(cfg)   # cfg: a TuneConfig (scripts/tune.py builds it with Hydra)

``settings`` (the config), ``space`` (keys and domains), ``objectives``, ``study`` (ask, play, tell,
resume, share), ``results`` (trials.csv, best_overrides.txt, plots, TensorBoard) and ``rerun`` (the
winner's curse: the best on a fresh seed, with Welch tests). Imports no hydra.
"""

from paltorch.tune.objectives import OBJECTIVES, Objective
from paltorch.tune.settings import RerunSettings, TuneConfig, TuneSettings
from paltorch.tune.space import Param, parse_space
from paltorch.tune.study import TuneResult, run_study

__all__ = ["OBJECTIVES", "Objective", "Param", "RerunSettings", "TuneConfig", "TuneResult", "TuneSettings",
           "parse_space", "run_study"]  # fmt: skip
