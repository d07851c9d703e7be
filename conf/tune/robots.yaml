# A heterogeneous space: each robot's commander chosen on its own (5^5 = 3125 teams), TPE.
name: robots
space:
  commander:
    robots: [none, TS, TN, FS, FN]
objectives: [team_ed]
trials: 64
batch: 16
sampler: tpe
