"""Operation counts of an optimised IR function as `rdm.emit` prints it (the figures in manifest.json
and the report), counted once, on the IR.

add = add, sub and neg; mul = mul and div; calls by name, where the sines and cosines the batched
`<robot>_sincos_N` helper evaluates count as one sin and one cos per angle (its polynomial kernels are
the implementation of sin/cos, listed apart like libm's); cmp = comparisons. A product printed fused
with the sum that uses it (`RDM_FMA`, `RDM_FMS`, `RDM_FNMA`) stays one mul and one add, and is counted
apart as `fma`; lines = statements of the C function body. Constants, inputs and selects cost nothing.
The loops of a product (ir.Product) count what they execute, over their padded width (Product.ops).
tests/test_contracts.py reads the same counts off the emitted C text and checks that both agree.
"""
from __future__ import annotations

from . import emit, ir

_KIND = {"add": "add", "sub": "add", "neg": "add", "mul": "mul", "div": "mul", "lt": "cmp"}


def count(fn: ir.Function) -> dict:
    """{'add', 'mul', 'total', 'fma', 'calls': {name: n}, 'cmp', 'lines'} of `fn`."""
    batch, early = emit.trig_batch(fn)
    c = {"add": 0, "mul": 0, "cmp": 0}
    calls = {"sin": len(batch), "cos": len(batch)} if batch else {}
    for n in fn.nodes:
        op = n[0]
        if op in _KIND:
            c[_KIND[op]] += 1
        elif op in ir.CALLS and not (op in ("sin", "cos") and n[1] in batch):
            calls[op] = calls.get(op, 0) + 1
    fma = len(emit.fusions(fn))
    for p in fn.products:
        ops = p.ops(emit.lanes(p.cols))
        c["add"] += ops["add"]
        c["mul"] += ops["mul"]
        fma += ops["fma"]
    return {"add": c["add"], "mul": c["mul"], "total": c["add"] + c["mul"], "fma": fma,
            "calls": calls, "cmp": c["cmp"], "lines": len(emit.body(fn, "robot", (batch, early)))}
