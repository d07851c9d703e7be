"""numba's lowering with the state namedtuples read field by field (compile time; the same semantics).

The compiled engine passes its state as namedtuples of arrays (``ArenaArrays`` has about 50, each
an LLVM struct of 7 fields). numba keeps a namedtuple variable in a stack slot and lowers
``st.x`` as a load of the whole tuple followed by ``extractvalue``; every store to such a variable
first loads the old value (to decref it), and every ``del`` loads it again and zero-fills the slot.
LLVM's SROA then splits each of those aggregate loads into hundreds of scalar ones before it
deletes them: in the fused loop's kernel, about 900 loads of 350-field aggregates, most of the
30 s LLVM spent on its function passes (``docs/performance.md`` section 13).

``SlotLower``, for functions compiled without numba's reference counting (``_nrt=False``, every
kernel of the engine), loads the one field (``getelementptr`` + ``load``) and emits no load where
there is nothing to decref and no zero-fill: with NRT off, numba's ``incref`` / ``decref`` are no-ops,
so those loads and stores are dead. Functions that use NRT lower exactly as numba does.
``SlotNativeLowering`` is numba's lowering pass with this class; ``paltorch.compiled.arena.compiler``
uses it where the installed numba is the one this was written from (``applies``).
"""

from __future__ import annotations

from numba.core import cgutils, lowering, types
from numba.core.compiler_machinery import register_pass
from numba.core.typed_passes import NativeLowering

from paltorch.compiled.arena.inlining import digest

# sha256 of the sources of the numba functions this module changes or relies on (numba 0.68.1)
SOURCES = {
    "Lower.storevar": "16d897dd729a5836fc2d7d91fc47e6185ce28c281d311c454e83e659c987c6ec",
    "Lower.delvar": "45cd88aeddd83956f564f2c9a2e6e0fc3e480adde915bcf8b25ed0270aebda69",
    "Lower.getvar": "72ebe1d68e43f69063aad0207bfe14c212541e8f33653cadeb9d2d482c13f8cf",
    "Lower.loadvar": "dc1f6093a6145137a369222b01703410eb50fa80cea359abca338e4c5246cde8",
    "namedtuple_getattr": "54ffd696e4e9fd33cb7da5ee75c5432465289a155eec5feeb5433969a02043f5",
}


class SlotLower(lowering.Lower):
    """numba's ``Lower``: namedtuple fields loaded from their slot, no dead loads and stores (NRT off)."""

    def _in_slot(self, name: str) -> bool:
        """Whether variable ``name`` lives in a stack slot (not an SSA value of one block)."""
        return name not in self._blk_local_varmap and (
            name not in self._singly_assigned_vars or self._disable_sroa_like_opt
        )

    def lower_expr(self, resty, expr):
        if expr.op == "getattr" and not self.context.enable_nrt and not isinstance(resty, types.BoundFunction):
            ty = self.typeof(expr.value.name)
            if isinstance(ty, types.BaseNamedTuple) and self._in_slot(expr.value.name):
                index = ty.fields.index(expr.attr)
                field = cgutils.gep_inbounds(self.builder, self.getvar(expr.value.name), 0, index)
                return self.context.cast(self.builder, self.builder.load(field), ty[index], resty)
        return super().lower_expr(resty, expr)

    def storevar(self, value, name, argidx=None):
        if self.context.enable_nrt or argidx is not None:
            return super().storevar(value, name, argidx)
        self._alloca_var(name, self.typeof(name))
        if name in self._singly_assigned_vars and not self._disable_sroa_like_opt:
            self._blk_local_varmap[name] = value
            return
        ptr = self.getvar(name)
        if value.type != ptr.type.pointee:
            raise AssertionError(f"Storing {value.type} to ptr of {ptr.type.pointee} ('{name}')")
        self.builder.store(value, ptr)

    def delvar(self, name):
        if self.context.enable_nrt:
            return super().delvar(name)
        if name not in self._blk_local_varmap and not self._disable_sroa_like_opt:
            self._singly_assigned_vars.discard(name)
        self._alloca_var(name, self.typeof(name))


@register_pass(mutates_CFG=True, analysis_only=False)
class SlotNativeLowering(NativeLowering):
    """numba's ``NativeLowering`` with ``SlotLower``."""

    _name = "paltorch_native_lowering"

    @property
    def lowering_class(self):
        return SlotLower


def source_digests() -> dict[str, str]:
    """sha256 of the sources of the numba functions this module changes or relies on."""
    from numba.cpython import tupleobj

    L = lowering.Lower
    objs = {
        "Lower.storevar": L.storevar,
        "Lower.delvar": L.delvar,
        "Lower.getvar": L.getvar,
        "Lower.loadvar": L.loadvar,
    }
    objs["namedtuple_getattr"] = tupleobj.namedtuple_getattr
    return {name: digest(obj) for name, obj in objs.items()}


def applies() -> bool:
    """Whether the installed numba is the one this was written from (else the pipeline keeps numba's pass)."""
    return source_digests() == SOURCES
