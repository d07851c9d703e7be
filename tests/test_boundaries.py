"""Dependencies point down: paltorch.arena imports neither torchrl nor hydra (DESIGN §2)."""

from __future__ import annotations

import subprocess
import sys


def test_arena_imports_no_torchrl_or_hydra():
    code = (
        "import sys, paltorch.arena, paltorch.conformance; "
        "bad = [m for m in sys.modules if m.split('.')[0] in ('torchrl', 'hydra', 'tensordict', 'omegaconf')]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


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
