"""numba's ``inline="always"`` inliner without its deep copies of a callee it has just built.

Compile time only: the IR it produces is the IR numba produces, so the machine code is the same.

``InlineWorker.inline_function`` (numba 0.68) runs the untyped pipeline over the callee for every
call site, which gives a fresh IR no one else holds, and then ``inline_ir`` deep-copies that IR
twice: once to mutate it, once to return an unmutated copy that its one caller
(``InlineInlinables``) throws away. Each copy deep-copies every block with a memo of its own, so the
callee's whole scope (every variable) is copied once per block, and a nested inline copies the
already inlined subtree again at each level. On the fused loop's kernel that pass took 52 of the 112 s
of numba's passes (``docs/performance.md`` section 13; numba/numba#8989, NVIDIA/numba-cuda#689 describe it).
``FreshInlineInlinables``, the pass that ``paltorch.compiled.arena.compiler`` puts in numba's place
(for paltorch's functions only), inlines the fresh IR in place. Where numba's sources are not those
this was written from (another numba: ``applies``), the compiler keeps numba's pass: slower, the same.
``_inline_fresh_ir`` is numba's ``InlineWorker.inline_ir`` and ``FreshInlineInlinables.run_pass`` its
``InlineInlinables.run_pass`` (BSD-2-Clause, Copyright (c) 2012, Anaconda, Inc.), less the copies.
"""

from __future__ import annotations

import hashlib
import inspect

from numba.core import inline_closurecall as icc
from numba.core import ir, ir_utils, postproc
from numba.core.analysis import compute_cfg_from_blocks
from numba.core.compiler import DefaultPassBuilder
from numba.core.compiler_machinery import register_pass
from numba.core.ir_utils import (
    add_offset_to_labels,
    find_topo_order,
    guard,
    next_label,
    replace_vars,
    simplify_CFG,
)
from numba.core.untyped_passes import InlineInlinables

# sha256 of the sources of the numba functions this module reproduces (numba 0.68.1)
SOURCES = {
    "InlineWorker.inline_ir": "26fd2b7600c9d9295c925c2dd4d498929ef6ae43c09bf285298255527da5362b",
    "InlineWorker.inline_function": "1b53f183258e659da3c7dd47a5cd6dfb342016a03e20a079fb24f469d7c6d1e1",
    "InlineInlinables.run_pass": "71980c4f0e05ee1dc4ae3c610c5d363682a25c1d6d17401b2fd53a68a5f506b4",
}


def _inline_fresh_ir(worker, caller_ir, block, i, callee_ir, callee_freevars, arg_typs=None):
    """``InlineWorker.inline_ir`` for a ``callee_ir`` made for this call site: mutated in place."""
    if worker.validator is not None:
        worker.validator(callee_ir)
    scope = block.scope
    instr = block.body[i]
    call_expr = instr.value
    callee_blocks = callee_ir.blocks

    # 1. relabel callee_ir by adding an offset
    max_label = max(ir_utils._the_max_label.next(), max(caller_ir.blocks.keys()))
    callee_blocks = add_offset_to_labels(callee_blocks, max_label + 1)
    callee_blocks = simplify_CFG(callee_blocks)
    callee_ir.blocks = callee_blocks
    min_label = min(callee_blocks.keys())
    max_label = max(callee_blocks.keys())
    ir_utils._the_max_label.update(max_label)

    # 2. rename all local variables in callee_ir with new locals created in caller_ir
    callee_scopes = icc._get_all_scopes(callee_blocks)
    assert len(callee_scopes) == 1
    callee_scope = callee_scopes[0]
    var_dict = {}
    for var in tuple(callee_scope.localvars._con.values()):
        if var.name not in callee_freevars:
            inlined_name = icc._created_inlined_var_name(callee_ir.func_id.unique_name, var.name)
            new_var = scope.redefine(inlined_name, loc=var.loc)
            callee_scope.redefine(inlined_name, loc=var.loc)
            var_dict[var.name] = new_var
    replace_vars(callee_blocks, var_dict)

    # 3. replace formal parameters with actual arguments
    args = icc._get_callee_args(call_expr, callee_ir.func_id.func, block.body[i].loc, caller_ir)

    # 4. update typemap
    if worker._permit_update_type_and_call_maps:
        if arg_typs is None:
            raise TypeError("arg_typs should have a value not None")
        worker.update_type_and_call_maps(callee_ir, arg_typs)
        callee_blocks = callee_ir.blocks
    icc._replace_args_with(callee_blocks, args)

    # 5. split caller blocks into two
    new_blocks = []
    new_block = ir.Block(scope, block.loc)
    new_block.body = block.body[i + 1 :]
    new_label = next_label()
    caller_ir.blocks[new_label] = new_block
    new_blocks.append((new_label, new_block))
    block.body = block.body[:i]
    block.body.append(ir.Jump(min_label, instr.loc))

    # 6. replace Return with assignment to LHS
    topo_order = find_topo_order(callee_blocks)
    icc._replace_returns(callee_blocks, instr.target, new_label)
    if instr.target.name in caller_ir._definitions and call_expr in caller_ir._definitions[instr.target.name]:
        caller_ir._definitions[instr.target.name].remove(call_expr)

    # 7. insert all new blocks, and add back definitions
    for label in topo_order:
        blk = callee_blocks[label]
        blk.scope = scope
        icc._add_definitions(caller_ir, blk)
        caller_ir.blocks[label] = blk
        new_blocks.append((label, blk))
    return callee_ir, callee_blocks, var_dict, new_blocks


class FreshInlineWorker(icc.InlineWorker):
    """numba's ``InlineWorker`` whose callees inline their own callees with ``FreshInlineInlinables``
    and are inlined without copies."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._compiler_pipeline = untyped_pipeline

    def inline_function(self, caller_ir, block, i, function, arg_typs=None):
        """``InlineWorker.inline_function``: the callee's untyped IR, built for this call, inlined in place."""
        callee_ir = self.run_untyped_passes(function)
        return _inline_fresh_ir(self, caller_ir, block, i, callee_ir, function.__code__.co_freevars, arg_typs)


@register_pass(mutates_CFG=True, analysis_only=False)
class FreshInlineInlinables(InlineInlinables):
    """numba's ``InlineInlinables`` pass with a ``FreshInlineWorker`` (its ``run_pass``, the worker swapped)."""

    _name = "paltorch_inline_inlinables"

    def run_pass(self, state):
        worker = FreshInlineWorker(
            state.typingctx,
            state.targetctx,
            state.locals,
            state.pipeline,
            state.flags,
            validator=icc.callee_ir_validator,
        )
        modified = False
        work_list = list(state.func_ir.blocks.items())
        while work_list:
            _, block = work_list.pop()
            for i, instr in enumerate(block.body):
                if isinstance(instr, ir.Assign):
                    expr = instr.value
                    if isinstance(expr, ir.Expr) and expr.op == "call":
                        if guard(self._do_work, state, work_list, block, i, expr, worker):
                            modified = True
                            break  # the block structure changed
        if modified:
            cfg = compute_cfg_from_blocks(state.func_ir.blocks)
            for dead in cfg.dead_nodes():
                del state.func_ir.blocks[dead]
            postproc.PostProcessor(state.func_ir).run()
            state.func_ir.blocks = simplify_CFG(state.func_ir.blocks)
        return True


def untyped_pipeline(state, name: str = "untyped"):
    """numba's untyped pipeline with ``FreshInlineInlinables`` (the callees' inliner)."""
    return swap_passes(
        DefaultPassBuilder.define_untyped_pipeline(state, name), {InlineInlinables: FreshInlineInlinables}
    )


def swap_passes(pm, swaps: dict):
    """``pm`` with each pass class that is a key of ``swaps`` replaced by its value."""
    pm.passes = [(swaps.get(cls, cls), description) for cls, description in pm.passes]
    pm._finalized = False
    return pm


def source_digests() -> dict[str, str]:
    """sha256 of the sources of the numba functions this module reproduces."""
    return {name: digest(obj) for name, obj in _reproduced().items()}


def _reproduced() -> dict:
    return {
        "InlineWorker.inline_ir": icc.InlineWorker.inline_ir,
        "InlineWorker.inline_function": icc.InlineWorker.inline_function,
        "InlineInlinables.run_pass": InlineInlinables.run_pass,
    }


def digest(obj) -> str:
    """sha256 of ``obj``'s source."""
    return hashlib.sha256(inspect.getsource(obj).encode()).hexdigest()


def applies() -> bool:
    """Whether the installed numba is the one this was written from (else the pipeline keeps numba's pass)."""
    return source_digests() == SOURCES
