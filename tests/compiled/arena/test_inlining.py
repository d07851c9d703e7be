"""``PalCompiler`` (``paltorch.compiled.arena.compiler``) against numba's own compiler.

A kernel with nested ``inline="always"`` functions over a namedtuple of arrays (the same callee at
several sites, loops, branches, a literal flag, returns from inside branches, a namedtuple variable
assigned twice) compiles three ways, each in a fresh process of its own (numba names functions by a
per-process counter, so only fresh processes give comparable text): with numba's compiler, with
``PalCompiler`` swapping only the inliner, and with ``PalCompiler`` whole. The inliner alone gives
numba's LLVM IR and assembly; the whole compiler gives the same numbers. (The engine's kernels, all
compiled by ``PalCompiler``, are checked bit for bit against the torch engine and the real engine's
traces by the rest of the suite.)
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numba
import pytest

from paltorch.compiled.arena import compiler, inlining, lowering

ROOT = Path(__file__).resolve().parents[3]

_KERNEL = textwrap.dedent(
    """
    import hashlib, json, sys
    from collections import namedtuple
    import numpy as np
    import numba
    from numba.core.typed_passes import NativeLowering
    from paltorch.compiled.arena import compiler
    mode = sys.argv[1]
    if mode == "inliner":
        del compiler._SWAPS[NativeLowering]
    options = dict(fastmath=False, error_model="numpy", _nrt=False)
    if mode != "numba":
        options["pipeline_class"] = compiler.PalCompiler
    jit, jit_inline = numba.njit(**options), numba.njit(inline="always", **options)
    jit_nogil = numba.njit(nogil=True, **options)
    State = namedtuple("State", "x y alive energy")

    @jit
    def clamp(v, lo, hi):
        return lo if v < lo else (hi if v > hi else v)

    @jit_inline
    def damage(b, i, st, amount):
        st.energy[b, i] = clamp(st.energy[b, i] - amount, 0.0, 100.0)
        if st.energy[b, i] == 0.0:
            st.alive[b, i] = False
            return 1
        return 0

    @jit_inline
    def move(b, i, st, full):
        for k in range(3):
            st.x[b, i] += 0.5 * k
            if st.x[b, i] > 10.0:
                return damage(b, i, st, 2.0)
        if full:
            st.y[b, i] = clamp(st.y[b, i] + st.x[b, i], -5.0, 5.0)
        return damage(b, i, st, 0.25)

    @jit_inline
    def step_battle(b, st, full):
        deaths = 0
        for i in range(st.x.shape[1]):
            if st.alive[b, i]:
                deaths += move(b, i, st, full)
                deaths += damage(b, i, st, st.y[b, i])
        return deaths

    @jit_nogil
    def kernel(st, other, lo, hi):
        total = 0
        for b in range(lo, hi):
            s = st if b % 2 == 0 else other
            total += step_battle(b, s, True) + step_battle(b, st, False)
        return total

    b, n = 3, 4
    st = State(np.linspace(0, 12, b * n).reshape(b, n), np.zeros((b, n)), np.ones((b, n), np.bool_),
               np.full((b, n), 3.0))
    other = State(st.x.copy(), st.y.copy(), st.alive.copy(), st.energy.copy())
    deaths = kernel(st, other, 0, b)
    (cres,) = kernel.overloads.values()
    digest = lambda text: hashlib.sha256(text.encode()).hexdigest()
    print(json.dumps({"swaps": len(compiler._SWAPS), "deaths": int(deaths),
                      "energy": st.energy.tolist() + other.energy.tolist(), "y": st.y.tolist() + other.y.tolist(),
                      "llvm": digest(cres.library.get_llvm_str()), "asm": digest(cres.library.get_asm_str())}))
    """
)


def _compile(mode: str, cache: Path) -> dict:
    env = {"NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", _KERNEL, mode], cwd=ROOT, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_pal_compiler_inlines_as_numba_does_and_computes_the_same(tmp_path):
    ref, inliner, pal = (_compile(mode, tmp_path / mode) for mode in ("numba", "inliner", "pal"))
    assert (inliner["swaps"], pal["swaps"]) == (1, 2)
    assert inliner["llvm"] == ref["llvm"] and inliner["asm"] == ref["asm"]  # the same machine code
    assert pal["asm"] != ref["asm"]  # the lowering changed it ...
    for key in ("deaths", "energy", "y"):  # ... and not what it computes
        assert pal[key] == ref[key] == inliner[key]


@pytest.mark.skipif(numba.__version__ != "0.68.1", reason="the swaps were written from numba 0.68.1")
def test_both_swaps_apply_to_the_numba_the_project_pins():
    assert inlining.applies(), f"numba {numba.__version__}: {inlining.source_digests()}"
    assert lowering.applies(), f"numba {numba.__version__}: {lowering.source_digests()}"
    assert set(compiler.swaps().values()) == {inlining.FreshInlineInlinables, lowering.SlotNativeLowering}


def test_another_numba_source_swaps_nothing(monkeypatch):
    monkeypatch.setattr(inlining, "SOURCES", {name: "0" * 64 for name in inlining.SOURCES})
    monkeypatch.setattr(lowering, "SOURCES", {name: "0" * 64 for name in lowering.SOURCES})
    assert compiler.swaps() == {}
