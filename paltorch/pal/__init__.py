"""The Personality Adjusted Learner: MBTI reward adjustment (Eq. 3) and tabular Q-learning (Eq. 1).

Public classes at package level, as TorchRL exports its modules::

    from paltorch.pal import PersonalityReward, QTables, EpsilonGreedyPolicy, TabularQLearner, TabularQLoss

Agent models as data (personality specs, per-robot teams, tallies): ``paltorch.pal.models``.
"""

from paltorch.pal.loss import TabularQLoss
from paltorch.pal.models import ModelError, check_tallies, resolve_spec, spec_label
from paltorch.pal.personality import PERSONALITIES, ROLES, TALLIES, check_personality, reward_factors
from paltorch.pal.qtable import EpsilonGreedyPolicy, QTables, TabularQLearner, greedy_random_ties
from paltorch.pal.transforms import PersonalityReward

__all__ = [
    "EpsilonGreedyPolicy",
    "ModelError",
    "PERSONALITIES",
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
