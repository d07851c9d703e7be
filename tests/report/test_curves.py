"""Epoch means drop the partial epoch; the SE is std(ddof=1)/sqrt(n), 0 for one replication."""

from __future__ import annotations

import math

import numpy as np

from paltorch.report.curves import epoch_means, mean_se


def test_epoch_means_whole_epochs_only():
    values = np.arange(14, dtype=float).reshape(2, 7)  # 2 epochs of 3, one round dropped
    assert epoch_means(values, 3).tolist() == [[1.0, 4.0], [8.0, 11.0]]
    assert epoch_means(values, 8).shape == (2, 0)


def test_mean_se():
    mean, se = mean_se(np.array([[1.0, 0.0], [3.0, 0.0]]))
    assert mean.tolist() == [2.0, 0.0] and se.tolist() == [math.sqrt(2.0) / math.sqrt(2.0), 0.0]
    assert mean_se(np.array([[5.0]]))[1].tolist() == [0.0]
