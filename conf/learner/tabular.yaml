# Eq. 1 tabular Q-learning, one table per agent (the paper's learner; learner=default is the same).
defaults:
  - default
