# @package _global_
# Study I: the 12 cases against the static opponent (Table 6 cases 1-12) as one batch.
experiment:
  name: study1                # experiment name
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
run_name: study1           # the run folder: outputs/study1/seed<seed>/<case>/
