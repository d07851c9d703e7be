"""The Personality Adjusted Learner: MBTI reward adjustment (Eq. 3) and tabular Q-learning (Eq. 1)."""
