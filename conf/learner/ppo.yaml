# Independent PPO of every agent (paltorch.pal.ppo): an actor and a critic per replication, team and role
# (share: team) or per robot (share: robot), on TorchRL's ProbabilisticActor, ValueOperator, GAE and ClipPPOLoss.
# A sample is one decision (an agent whose action still runs is not asked); PersonalityReward (Eq. 3) scales the
# rewards as for the tabular learner, and no advantage normalisation divides it out.
name: ppo
alpha: null               # the tabular learner's step size; the networks use lr
epsilon: null             # PPO explores by sampling its policy
gamma: 0.9                # discount per decision (as Eq. 1), in [0, 1]
lr: 0.0003                # Adam's learning rate
hidden: [64, 64]          # hidden layer widths of the actor and of the critic (ReLU)
share: team               # team: the robots of a team share a role's networks; robot: networks per robot
rollout_turns: 128        # turns per rollout; the decisions completed meanwhile are its samples
epochs: 4                 # full-batch gradient steps per rollout
clip_epsilon: 0.2         # PPO's clip of the probability ratio
gae_lambda: 0.95          # GAE's lambda, along each agent's decisions
entropy_coef: 0.01        # weight of the entropy bonus
critic_coef: 0.5          # weight of the critic's squared-error loss
discount: action          # gamma once per completed action (the only one PPO takes)
reward_adjustment: scale  # Eq. 3 on a negative base reward, as for the tabular learner
device: cpu               # the networks, replay and gradient steps: cpu or cuda[:N] (the engine stays on the CPU)
