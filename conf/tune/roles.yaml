# One personality per role of the PAL team (the paper's five each: 5^3 = 125 compositions), TPE.
name: roles
space:
  commander: [none, TS, TN, FS, FN]
  driver: [none, TS, TN, FS, FN]
  gunner: [none, TS, TN, FS, FN]
objectives: [team_ed]     # see paltorch.tune.objectives: team_ed, win_rate, ed_difference, opponent_ed, ed_gap
trials: 40                # trials of the study
batch: 8                  # trials played as one batch (8 trials x experiment.replications battles)
sampler: tpe
