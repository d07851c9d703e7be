# @package _global_
# The study the paper recommends, as a multirun: commander FN, driver x gunner varied together (16 cases).
defaults:
  - override /commander: FN
hydra:
  sweeper:
    params:
      driver: TS,TN,FS,FN
      gunner: TS,TN,FS,FN
  sweep:
    dir: ${multirun_root}/future_work/${opponent.name}/seed${seed}
    subdir: ${run_name}
