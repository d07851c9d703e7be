# @package _global_
# The paper's recommended study: commander FN, driver x gunner varied together (16 cases); opponent from the opponent group.
experiment:
  name: future_work                # experiment name
  cases:                    # opponent and personalities of each case, in batch order
    - {opponent: "${opponent.name}", commander: FN, driver: TS, gunner: TS}
    - {opponent: "${opponent.name}", commander: FN, driver: TS, gunner: TN}
    - {opponent: "${opponent.name}", commander: FN, driver: TS, gunner: FS}
    - {opponent: "${opponent.name}", commander: FN, driver: TS, gunner: FN}
    - {opponent: "${opponent.name}", commander: FN, driver: TN, gunner: TS}
    - {opponent: "${opponent.name}", commander: FN, driver: TN, gunner: TN}
    - {opponent: "${opponent.name}", commander: FN, driver: TN, gunner: FS}
    - {opponent: "${opponent.name}", commander: FN, driver: TN, gunner: FN}
    - {opponent: "${opponent.name}", commander: FN, driver: FS, gunner: TS}
    - {opponent: "${opponent.name}", commander: FN, driver: FS, gunner: TN}
    - {opponent: "${opponent.name}", commander: FN, driver: FS, gunner: FS}
    - {opponent: "${opponent.name}", commander: FN, driver: FS, gunner: FN}
    - {opponent: "${opponent.name}", commander: FN, driver: FN, gunner: TS}
    - {opponent: "${opponent.name}", commander: FN, driver: FN, gunner: TN}
    - {opponent: "${opponent.name}", commander: FN, driver: FN, gunner: FS}
    - {opponent: "${opponent.name}", commander: FN, driver: FN, gunner: FN}
run_name: "future_work-${opponent.name}"           # the run folder: outputs/future_work-${opponent.name}/seed<seed>/<case>/
