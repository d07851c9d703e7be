"""The compiled engine's numba compiler: numba's nopython pipeline with two passes swapped.

``jit`` and its kin (``paltorch.compiled.arena.jit``) compile with ``PalCompiler``, a numba
``CompilerBase`` (numba's extension point for custom pipelines), so the swaps touch paltorch's
functions only:

- ``InlineInlinables`` -> ``inlining.FreshInlineInlinables``: the same IR without numba's deep copies
  of a callee it has just built (the same machine code);
- ``NativeLowering`` -> ``lowering.SlotNativeLowering``: the state namedtuples read field by field
  and no dead loads (the same semantics; LLVM has far less to delete).

Each swap applies only where numba's sources are those it was written from (``numba==0.68.1``);
elsewhere numba's own pass runs, and the engine compiles as before, only more slowly. On the
fused loop's kernel the two cut numba's compile from 131.7 s to 41.1 s (``docs/performance.md`` section 13).
"""

from __future__ import annotations

from numba.core.compiler import CompilerBase, DefaultPassBuilder
from numba.core.typed_passes import NativeLowering
from numba.core.untyped_passes import InlineInlinables

from paltorch.compiled.arena import inlining, lowering


def swaps() -> dict:
    """The pass classes ``PalCompiler`` replaces, each by its own: only those that apply to this numba."""
    out = {}
    if inlining.applies():
        out[InlineInlinables] = inlining.FreshInlineInlinables
    if lowering.applies():
        out[NativeLowering] = lowering.SlotNativeLowering
    return out


_SWAPS = swaps()


class PalCompiler(CompilerBase):
    """numba's default compiler (``numba.core.compiler.Compiler``) with ``swaps()`` in its nopython pipeline."""

    def define_pipelines(self):
        if self.state.flags.force_pyobject:
            return [DefaultPassBuilder.define_objectmode_pipeline(self.state)]
        pm = inlining.swap_passes(DefaultPassBuilder.define_nopython_pipeline(self.state), _SWAPS)
        pm.finalize()
        return [pm]
