"""Energy derivative (DESIGN §3.7) by hand, epochs and standard errors."""

from __future__ import annotations

import math

import torch
from tensordict import TensorDict

from paltorch.metrics.energy_derivative import epochs, mean_and_standard_error, robot_ed, team_ed


def test_robot_and_team_ed():
    # a survivor 100 -> 40 in 300 turns; the dead (energy 0) after 50 turns; a leader 200 -> 200
    final = torch.tensor([[[40.0, 0.0, 200.0]]], dtype=torch.float64)
    start = torch.tensor([[[100.0, 100.0, 200.0]]], dtype=torch.float64)
    turns = torch.tensor([[[300, 50, 300]]])
    assert robot_ed(final, start, turns)[0, 0].tolist() == [-0.2, -2.0, 0.0]
    robots = TensorDict({"energy": final, "energy_start": start, "turns_fought": turns}, batch_size=(1, 1, 3))
    assert float(team_ed(robots)[0, 0]) == (-0.2 - 2.0 + 0.0) / 3


def test_epochs_and_standard_error():
    curve = torch.arange(12, dtype=torch.float64).view(2, 6)
    assert epochs(curve, 3).tolist() == [[1.0, 4.0], [7.0, 10.0]]
    mean, se = mean_and_standard_error(torch.tensor([[1.0], [3.0]], dtype=torch.float64))
    assert float(mean[0]) == 2.0 and float(se[0]) == math.sqrt(2.0) / math.sqrt(2.0)
