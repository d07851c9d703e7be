# Eq. 1 tabular Q-learning, one table per agent (docs/guide.md, the [A] assumptions); learner=dqn: deep Q-networks (conf/learner/dqn.yaml).
name: tabular             # the learner: tabular (this file), dqn or ppo
alpha: 0.1                # [A] learning rate, in [0, 1] (0: no learning)
gamma: 0.9                # [A] discount factor, in [0, 1]
epsilon: 0.1              # [A] exploration rate of the epsilon-greedy policy, in [0, 1]
reward_adjustment: scale  # Eq. 3 on a negative base reward: scale (the paper's, as printed: multiplied too),
                          # gains (only rewards > 0 are scaled) or bonus (r * (2 - factor) for r < 0); a variation
