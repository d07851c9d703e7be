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
