# @package _global_
# A tiny preset for tests and CI: 2 replications x 4 rounds of at most 60 turns; seconds to run.
experiment:
  replications: 2         # battles per case
  rounds: 4               # rounds per battle
  epoch_rounds: 2         # rounds per epoch (2 epochs)
arena:
  max_round_turns: 60     # truncate rounds so that they stay short
logger:
  progress: false         # no progress bar in logs
output_root: outputs/debug   # keep debug runs apart from real ones
multirun_root: multirun/debug
