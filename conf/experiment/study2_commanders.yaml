# @package _global_
# Study II's commander cases and the case without personality (the learning opponent), as one batch:
# the commander ranking (FN best, TS worst; docs/reproduction.md) for any learner, e.g.
# `python scripts/train.py experiment=study2_commanders learner=dqn env.observation=features` (docs/neural.md).
experiment:
  name: study2_commanders   # experiment name
  cases:                    # opponent and personalities of each case, in batch order
    - {opponent: learning}
    - {opponent: learning, commander: TS}
    - {opponent: learning, commander: TN}
    - {opponent: learning, commander: FS}
    - {opponent: learning, commander: FN}
run_name: study2_commanders  # the run folder: outputs/study2_commanders/seed<seed>/<case>/
