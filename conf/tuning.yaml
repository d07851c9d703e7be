# scripts/tune.py's primary config: the training config (conf/config.yaml: the base case or
# experiment every trial starts from, with all its groups and overrides) plus the study (group tune).
# e.g. `python scripts/tune.py tune=roles tune.trials=40`, `python scripts/tune.py debug=fast tune.trials=4`.
defaults:
  - config                # everything scripts/train.py takes
  - tune: roles           # the search preset: roles, grid_roles, robots, vectors, tactics
  - _self_

run_name: tune-${tune.name}   # the study's folder: <output_root>/tune-<preset>/seed<seed>/
