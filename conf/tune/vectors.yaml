# Continuous preference vectors: the commanders' A = (A_S, A_N, A_T, A_F), each entry in [0, 2].
# Two objectives (team ED and win rate) give a Pareto front.
name: vectors
space:
  commander:
    A: {low: 0.0, high: 2.0}
objectives: [team_ed, win_rate]
trials: 48
batch: 16
sampler: tpe
