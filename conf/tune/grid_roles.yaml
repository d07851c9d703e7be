# Every one of the 5^3 = 125 uniform compositions once, as ONE batch (125 x replications battles):
# the exhaustive answer to "which commander, driver and gunner personalities are best".
name: grid_roles
space:
  commander: [none, TS, TN, FS, FN]
  driver: [none, TS, TN, FS, FN]
  gunner: [none, TS, TN, FS, FN]
objectives: [team_ed]
trials: 125
batch: 125
sampler: grid
