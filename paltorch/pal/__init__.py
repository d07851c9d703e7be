"""The Personality Adjusted Learner: MBTI reward adjustment (Eq. 3), tabular Q-learning (Eq. 1), and
the neural learners (DQN, PPO) on TorchRL's modules.

Public classes at package level, as TorchRL exports its modules::

    from paltorch.pal import PersonalityReward, QTables, EpsilonGreedyPolicy, TabularQLearner, TabularQLoss
    from paltorch.pal import NeuralAgents, NeuralEpsilonGreedyPolicy, DQNLearner  # learner=dqn
    from paltorch.pal import NeuralActorCritic, NeuralSamplingPolicy, PPOLearner  # learner=ppo

Agent models as data (personality specs, per-robot teams, tallies): ``paltorch.pal.models``.
"""

from paltorch.pal.dqn import DQNLearner, NeuralAgents, NeuralEpsilonGreedyPolicy
from paltorch.pal.loss import TabularQLoss
from paltorch.pal.models import ModelError, check_tallies, resolve_spec, spec_label
from paltorch.pal.personality import PERSONALITIES, ROLES, TALLIES, check_personality, reward_factors
from paltorch.pal.ppo import NeuralActorCritic, NeuralSamplingPolicy, PPOLearner
from paltorch.pal.qtable import EpsilonGreedyPolicy, QTables, TabularQLearner, greedy_random_ties
from paltorch.pal.transforms import PersonalityReward

__all__ = [
    "DQNLearner",
    "EpsilonGreedyPolicy",
    "ModelError",
    "NeuralActorCritic",
    "NeuralAgents",
    "NeuralEpsilonGreedyPolicy",
    "NeuralSamplingPolicy",
    "PERSONALITIES",
    "PPOLearner",
    "PersonalityReward",
    "QTables",
    "ROLES",
    "TALLIES",
    "TabularQLearner",
    "TabularQLoss",
    "check_personality",
    "check_tallies",
    "greedy_random_ties",
    "resolve_spec",
    "reward_factors",
    "spec_label",
]
