# @package _global_
# The paper's 24 cases (Table 6) as a multirun: `python scripts/train.py -m +sweep=paper24`.
hydra:
  sweeper:
    params:
      opponent: static,learning   # Study I and Study II
      case: glob(*)               # the 12 role x personality cases
  sweep:
    dir: ${multirun_root}/paper24/seed${seed}   # one stable folder per seed; one subfolder per case
    subdir: ${run_name}
