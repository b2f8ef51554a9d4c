"""Printer: IR -> C99 through the Jinja2 templates (`rdm/templates`).

Each non-trivial node becomes `const double vK = ...;`, inputs are read in place, constants are
printed with 17 significant digits (negative ones in parentheses, so a sign is never an operation).
sin/cos of the joint angles are evaluated in one call of a vectorisable helper (fdlibm's kernels,
template source.c.j2) instead of one libm call each. A product whose only use is a sum is printed
fused with it, `RDM_FMA(a, b, c)` = a b + c (also a b - c and c - a b), which the template maps to C99's
fma() where the target has a fast one (FP_FAST_FMA) and to plain arithmetic elsewhere: ISO C modes of
GCC (-std=c99) never contract a b + c by themselves. Where both terms of a sum are such products, the one
whose factors are ready last is fused, so the recursion's critical path is one operation shorter.
"""
from __future__ import annotations

from pathlib import Path

import jinja2

from . import ir
from .derive.chain import DEFAULT_LEVEL

_TEMPLATES = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
                                trim_blocks=True, lstrip_blocks=False, keep_trailing_newline=True,
                                undefined=jinja2.StrictUndefined)
_INFIX = {"add": "+", "sub": "-", "mul": "*", "div": "/", "lt": "<"}
_LATENCY = {"sin": 20, "cos": 20, "sqrt": 16, "div": 14}     # in cycles; the rest 4 (add, mul, fma)
MIN_BATCH = 3        # batch sin/cos of this many angles or more
LANE_MULTIPLE = 4    # pad the batch so the helper's loop vectorises without a remainder


def literal(v: float) -> str:
    s = repr(float(v))
    if "e" in s or "E" in s:
        s = f"{v:.17g}"
        if "." not in s.split("e")[0]:
            m, e = s.split("e")
            s = f"{m}.0e{e}"
    return f"({s})" if v < 0 else s


def params(fn: ir.Function) -> str:
    ins = [f"const double *{n}" for n, _, _ in fn.inputs]
    outs = [f"double *{n}" for n, _, _ in fn.outputs]
    return ", ".join(ins + outs)


def trig_batch(fn: ir.Function) -> list:
    """The arguments of sin/cos that depend on the inputs alone (joint angles, maybe plus an offset):
    they are evaluated together by the vectorised `<robot>_sincos_N` helper. [] if fewer than
    MIN_BATCH (one or two pairs are cheaper through libm)."""
    early = set()
    for k, n in enumerate(fn.nodes):
        if n[0] in ("in", "const") or (n[0] in ("add", "sub", "neg") and all(a in early for a in n[1:])):
            early.add(k)
    args = []
    for n in fn.nodes:
        if n[0] in ("sin", "cos") and n[1] in early and n[1] not in args:
            args.append(n[1])
    return (args, early) if len(args) >= MIN_BATCH else ([], set())


def lanes(k: int) -> int:
    return -(-k // LANE_MULTIPLE) * LANE_MULTIPLE


def fusions(fn: ir.Function) -> dict:
    """{sum node: (macro, product node, other term)} for every sum printed as a fused multiply-add.
    A product qualifies if the sum is its only use; between two, the one with the later factors is
    fused (estimated ready times, _LATENCY)."""
    uses = [0] * len(fn.nodes)
    for n in fn.nodes:
        if n[0] not in ("in", "const"):
            for x in n[1:]:
                uses[x] += 1
    for k in fn.outs:
        uses[k] += 1
    ready = [0] * len(fn.nodes)
    fused = {}
    for k, n in enumerate(fn.nodes):
        if n[0] in ("in", "const"):
            continue
        ready[k] = max(ready[x] for x in n[1:]) + _LATENCY.get(n[0], 4)
        if n[0] not in ("add", "sub"):
            continue
        best = None
        for pos in (0, 1):
            p, other = n[1 + pos], n[2 - pos]
            if fn.nodes[p][0] != "mul" or uses[p] != 1:
                continue
            t = max(ready[fn.nodes[p][1]], ready[fn.nodes[p][2]], ready[other]) + 4
            if best is None or t < best[0]:
                macro = "RDM_FMA" if n[0] == "add" else ("RDM_FMS" if pos == 0 else "RDM_FNMA")
                best = (t, (macro, p, other))
        if best is not None:
            ready[k], fused[k] = best
    return fused


def body(fn: ir.Function, robot: str, batch_early) -> list:
    names = {}
    lines = []
    batch, early = batch_early
    slot = {a: i for i, a in enumerate(batch)}
    fused = fusions(fn)
    folded = {p for _, p, _ in fused.values()}

    def emit(k):
        n = fn.nodes[k]
        op = n[0]
        if op == "in":
            names[k] = f"{fn.inputs[n[1]][0]}[{n[2]}]"
            return
        if op == "const":
            names[k] = literal(n[1])
            return
        if op in ("sin", "cos") and n[1] in slot:
            names[k] = f"trig_{op[0]}[{slot[n[1]]}]"
            return
        if k in folded:             # printed inside the sum that uses it
            return
        a = [names[x] for x in n[1:] if x not in folded]
        if k in fused:
            macro, p, other = fused[k]
            f1, f2 = (names[x] for x in fn.nodes[p][1:])
            expr = f"{macro}({f1}, {f2}, {names[other]})"
        elif op in _INFIX:
            expr = f"{a[0]} {_INFIX[op]} {a[1]}"
        elif op == "neg":
            expr = f"-{a[0]}"
        elif op == "select":
            expr = f"{a[0]} ? {a[1]} : {a[2]}"
        else:
            expr = f"{op}({a[0]})"
        name = f"v{k}"
        ctype = "const int" if op == "lt" else "const double"
        lines.append(f"{ctype} {name} = {expr};")
        names[k] = name

    if batch:
        for k in sorted(early):
            emit(k)
        nl = lanes(len(batch))
        xs = ", ".join([names[a] for a in batch] + ["0.0"] * (nl - len(batch)))
        lines.append(f"double trig_x[{nl}] = {{{xs}}}, trig_s[{nl}], trig_c[{nl}];  "
                     f"/* sin/cos of {len(batch)} angles */")
        lines.append(f"{robot}_sincos_{nl}(trig_x, trig_s, trig_c);")
    for k in range(len(fn.nodes)):
        if k not in early or not batch:
            emit(k)
    j = 0
    for oname, size, _ in fn.outputs:
        for i in range(size):
            lines.append(f"{oname}[{i}] = {names[fn.outs[j]]};")
            j += 1
    if not fn.nodes and not fn.outs:
        lines.append("(void)0;")
    # inputs a function never reads (e.g. qd of a robot whose C-matrix is zero) are marked used
    read = {n[1] for n in fn.nodes if n[0] == "in"}
    unused = [f"(void){name};" for i, (name, _, _) in enumerate(fn.inputs) if i not in read]
    return unused + lines


def render(robot: str, functions: list, specs: dict, meta: dict) -> tuple[str, str]:
    """Return (header, source) text for a list of optimised IR functions."""
    fs, sizes = [], set()
    for fn in functions:
        batch_early = trig_batch(fn)
        if batch_early[0]:
            sizes.add(lanes(len(batch_early[0])))
        short = fn.name[len(robot) + 1:]
        spec = specs[short]
        fs.append({
            "name": short, "symbol": fn.name, "doc": fn.doc, "thesis": spec.thesis, "params": params(fn),
            "inputs": [{"name": n, "size": s, "doc": d} for n, s, d in fn.inputs],
            "outputs": [{"name": n, "size": s, "doc": d} for n, s, d in fn.outputs],
            "body": body(fn, robot, batch_early)})
    ctx = dict({"level": DEFAULT_LEVEL}, **meta, robot=robot, guard=f"RDM_{robot.upper()}_H", functions=fs,
               sincos_sizes=sorted(sizes))
    return (_TEMPLATES.get_template("header.h.j2").render(**ctx),
            _TEMPLATES.get_template("source.c.j2").render(**ctx))
