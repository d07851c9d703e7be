"""Dependencies point down: paltorch.arena imports neither torchrl nor hydra (DESIGN §2)."""

from __future__ import annotations

import subprocess
import sys

import pytest


def test_arena_imports_no_torchrl_or_hydra():
    code = (
        "import sys, paltorch.arena, paltorch.conformance; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('torchrl', 'hydra', 'tensordict', 'omegaconf')]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.slow
def test_library_imports_no_hydra():
    """Only paltorch.config_store imports hydra (lazily); the run, its config and the CLI checks do not."""
    code = (
        "import sys, paltorch.training, paltorch.config, paltorch.cli, paltorch.report, paltorch.render, "
        "paltorch.config_store; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('hydra', 'omegaconf')]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.slow
def test_no_import_circle_between_training_and_replay():
    """``paltorch.replay`` builds its env with ``paltorch.learning.build``: it never imports the training run."""
    code = (
        "import sys, paltorch.replay; "
        "bad = [m for m in ('paltorch.training',) if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_pal_exports_its_public_classes():
    """``from paltorch.pal import ...`` as TorchRL exports its modules at package level."""
    from paltorch import pal
    from paltorch.pal.loss import TabularQLoss
    from paltorch.pal.qtable import EpsilonGreedyPolicy, QTables, TabularQLearner
    from paltorch.pal.transforms import PersonalityReward

    for cls in (PersonalityReward, TabularQLoss, QTables, EpsilonGreedyPolicy, TabularQLearner):
        assert getattr(pal, cls.__name__) is cls and cls.__name__ in pal.__all__
