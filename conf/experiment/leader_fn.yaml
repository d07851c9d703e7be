# @package _global_
# The leader's commander FN, the other four commanders varied (a mixed team: the paper's future-work
# study taken one step on), beside the all-none baseline; opponent from the opponent group.
experiment:
  name: leader_fn           # experiment name
  cases:                    # opponent and personalities of each case, in batch order
    - {opponent: "${opponent.name}"}                                          # baseline: no personality
    - {opponent: "${opponent.name}", commander: FN}                           # every commander FN
    - {opponent: "${opponent.name}", commander: [FN, none, none, none, none]}  # the leader's alone
    - {opponent: "${opponent.name}", commander: [FN, TS, TS, TS, TS]}
    - {opponent: "${opponent.name}", commander: [FN, TN, TN, TN, TN]}
    - {opponent: "${opponent.name}", commander: [FN, FS, FS, FS, FS]}
run_name: "leader_fn-${opponent.name}"   # the run folder: outputs/leader_fn-${opponent.name}/seed<seed>/<case>/
