# @package _global_
# All 24 cases of Table 6 (case 1 first) x 25 replications as one batch of 600 battles, in one process.
experiment:
  name: paper                # experiment name
  cases:                    # opponent and personalities of each case, in batch order
    - {opponent: static, commander: TS}
    - {opponent: static, commander: TN}
    - {opponent: static, commander: FS}
    - {opponent: static, commander: FN}
    - {opponent: static, gunner: TS}
    - {opponent: static, gunner: TN}
    - {opponent: static, gunner: FS}
    - {opponent: static, gunner: FN}
    - {opponent: static, driver: TS}
    - {opponent: static, driver: TN}
    - {opponent: static, driver: FS}
    - {opponent: static, driver: FN}
    - {opponent: learning, commander: TS}
    - {opponent: learning, commander: TN}
    - {opponent: learning, commander: FS}
    - {opponent: learning, commander: FN}
    - {opponent: learning, gunner: TS}
    - {opponent: learning, gunner: TN}
    - {opponent: learning, gunner: FS}
    - {opponent: learning, gunner: FN}
    - {opponent: learning, driver: TS}
    - {opponent: learning, driver: TN}
    - {opponent: learning, driver: FS}
    - {opponent: learning, driver: FN}
run_name: paper           # the run folder: outputs/paper/seed<seed>/<case>/
