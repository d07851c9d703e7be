# The information model of the paper: the S/N/T/F activations of each role's actions (Tables 3-5).
# One row [S, N, T, F] of numbers >= 0 per action, in action order; Eq. 3 weighs a row by the agent's A.
name: paper               # a label for the run's records (case.json, TensorBoard hparams)
commander:                 # Table 3
  - [0, 1, 0, 1]    # attacker_of_teammate
  - [1, 0, 1, 0]    # closest_enemy
  - [1, 0, 1, 0]    # last_shooter
  - [0, 1, 0, 1]    # teammates_target
driver:                 # Table 5
  - [1, 0, 0, 1]    # do_not_move
  - [1, 1, 2, 0]    # advance
  - [1, 1, 2, 0]    # retreat
  - [0, 2, 1, 1]    # spread_out
  - [1, 0, 0, 1]    # random
gunner:                 # Table 4
  - [1, 0, 0, 1]    # do_not_fire
  - [1, 0, 0, 1]    # fire_at_target
  - [0, 1, 1, 0]    # fire_at_group
  - [0, 1, 1, 0]    # lead_target
