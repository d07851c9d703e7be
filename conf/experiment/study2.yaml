# @package _global_
# Study II: the 12 cases against the learning opponent (Table 6 cases 13-24) as one batch.
experiment:
  name: study2                # experiment name
  cases:                    # opponent and personalities of each case, in batch order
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
run_name: study2           # the run folder: outputs/study2/seed<seed>/<case>/
