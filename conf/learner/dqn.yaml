# Deep Q-learning of every agent (paltorch.pal.dqn): one Q-network per replication, team and role (share: team)
# or per robot (share: robot), on TorchRL's QValueActor, DQNLoss, TensorDictReplayBuffer and SoftUpdate.
# PersonalityReward (Eq. 3) scales the rewards exactly as for the tabular learner.
name: dqn
alpha: null               # the tabular learner's step size; the networks use lr
gamma: 0.9                # discount, in [0, 1]: per completed action (discount: action) or per turn (turn)
epsilon: 0.1              # exploration rate at the end of the schedule, in [0, 1] (the tabular learner's [A] 0.1)
epsilon_start: 0.1        # exploration rate at a battle's first turn (0.1: constant, as the tabular learner's)
epsilon_turns: 20000      # turns over which epsilon falls linearly from epsilon_start to epsilon
lr: 0.0003                # Adam's learning rate
hidden: [64, 64]          # hidden layer widths (ReLU)
share: team               # team: the robots of a team share a role's network; robot: one network per robot
batch_size: 32            # transitions per network and gradient step
buffer_size: 4000         # transitions each network's replay ring holds (the oldest are overwritten; ~1.1 KB each with features)
update_every: 16          # turns between updates (replay ratio ~2.5 at batch_size 32)
updates: 1                # gradient steps per update
warmup: 200               # turns played before the first update (the replay rings fill meanwhile)
tau: 0.01                 # the target network's soft-update rate (SoftUpdate)
discount: action          # action: gamma once per completed action (as Eq. 1); turn: gamma^turns the action ran
double_dqn: false         # double-DQN targets
reward_adjustment: scale  # Eq. 3 on a negative base reward, as for the tabular learner
device: cpu               # the networks, replay and gradient steps: cpu or cuda[:N] (the engine stays on the CPU)
