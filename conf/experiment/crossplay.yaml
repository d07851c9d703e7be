# @package _global_
# A round robin of PAL teams, both sides learning: every ordered pair of experiment.teams plays
# experiment.replications battles, all pairs as one batch. The run folder gets crossplay.csv (the
# matrix of mean ED difference and win rate with standard errors), crossplay.png (its heatmaps) and
# ranking.csv (mean win rate and Bradley-Terry strength with 95% intervals). Here: the paper's
# five personalities as commanders.
experiment:
  name: crossplay
  teams:                     # name (optional) and the spec of each role; unlisted roles are none
    - {name: C_none, commander: none}
    - {name: C_TS, commander: TS}
    - {name: C_TN, commander: TN}
    - {name: C_FS, commander: FS}
    - {name: C_FN, commander: FN}
run_name: crossplay          # the run folder: outputs/crossplay/seed<seed>/<case>/
