"""Printer: IR -> C99 through the Jinja2 templates (`rdm/templates`).

Each non-trivial node becomes `const double vK = ...;`, inputs are read in place, constants are
printed with 17 significant digits (negative ones in parentheses, so a sign is never an operation).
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


def body(fn: ir.Function) -> list:
    names = {}
    lines = []
    uses = [0] * len(fn.nodes)
    for n in fn.nodes:
        if n[0] not in ("in", "const"):
            for a in n[1:]:
                uses[a] += 1
    for k, n in enumerate(fn.nodes):
        op = n[0]
        if op == "in":
            names[k] = f"{fn.inputs[n[1]][0]}[{n[2]}]"
            continue
        if op == "const":
            names[k] = literal(n[1])
            continue
        a = [names[x] for x in n[1:]]
        if op in _INFIX:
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
    fs = []
    for fn in functions:
        short = fn.name[len(robot) + 1:]
        spec = specs[short]
        fs.append({
            "name": short, "symbol": fn.name, "doc": fn.doc, "thesis": spec.thesis, "params": params(fn),
            "inputs": [{"name": n, "size": s, "doc": d} for n, s, d in fn.inputs],
            "outputs": [{"name": n, "size": s, "doc": d} for n, s, d in fn.outputs],
            "body": body(fn)})
    ctx = dict({"level": DEFAULT_LEVEL}, **meta, robot=robot, guard=f"RDM_{robot.upper()}_H", functions=fs)
    return (_TEMPLATES.get_template("header.h.j2").render(**ctx),
            _TEMPLATES.get_template("source.c.j2").render(**ctx))
