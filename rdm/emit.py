"""Printer: IR -> C99 through the Jinja2 templates (`rdm/templates`).

Each non-trivial node becomes `const double vK = ...;`, inputs are read in place, constants are
printed with 17 significant digits (negative ones in parentheses, so a sign is never an operation).
sin/cos of the joint angles are evaluated in one call of a vectorisable helper (fdlibm's kernels,
template source.c.j2) instead of one libm call each. A product whose only use is a sum is printed
fused with it, `RDM_FMA(a, b, c)` = a b + c (also a b - c and c - a b), which the template maps to C99's
fma() where the target has a fast one (FP_FAST_FMA) and to plain arithmetic elsewhere: ISO C modes of
GCC (-std=c99) never contract a b + c by themselves. Where both terms of a sum are such products, the one
whose factors are ready last is fused, so the recursion's critical path is one operation shorter.
Every template field is made by `rdm.escape` (the environment refuses any other str), and a folded
constant that is not finite is refused with the function and the outputs it reaches.
"""
from __future__ import annotations

import math
from pathlib import Path, PurePath

import jinja2

from . import ir
from .errors import RdmInputError
from .escape import Escaped, c_code, c_comment, c_identifier


def _only_escaped(value):
    """The templates' finalize: print numbers and rdm.escape output, refuse anything else."""
    if isinstance(value, Escaped) or (isinstance(value, int) and not isinstance(value, bool)):
        return value
    raise TypeError(f"template field {value!r:.60} did not come through rdm.escape")


TEMPLATES = jinja2.Environment(loader=jinja2.FileSystemLoader(Path(__file__).parent / "templates"),
                                trim_blocks=True, lstrip_blocks=False, keep_trailing_newline=True,
                                undefined=jinja2.StrictUndefined, finalize=_only_escaped, autoescape=False)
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


def params(fn: ir.Function) -> Escaped:
    ins = [f"const double *{c_identifier(n, 'inputs', mixed_case=True)}" for n, _, _ in fn.inputs]
    outs = [f"double *{c_identifier(n, 'outputs', mixed_case=True)}" for n, _, _ in fn.outputs]
    return c_code(", ".join(ins + outs))


def _refuse_nonfinite(fn: ir.Function, short: str):
    """RdmInputError naming the function and the outputs a non-finite folded constant reaches."""
    bad = next((k for k, n in enumerate(fn.nodes) if n[0] == "const" and not math.isfinite(n[1])), None)
    if bad is None:
        return
    tainted = {bad}
    for k, n in enumerate(fn.nodes):
        if n[0] not in ("in", "const") and any(x in tainted for x in n[1:]):
            tainted.add(k)
    flat = _stored_elements(fn)
    reached = [flat[j] for j, k in enumerate(fn.outs) if k in tainted]
    shown = ", ".join(reached[:4]) + (", ..." if len(reached) > 4 else "")
    raise RdmInputError(short, f"a folded constant is {fn.nodes[bad][1]} (reaches {shown or 'no output'}): "
                               f"a robot parameter is too large for double precision")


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
    """[(statement, comment or None)] of the function's C body, each through rdm.escape. The outputs are
    stored after the last statement, or for a streamed function (`ir.schedule`) each where its value is
    formed, every input read into a local first (a function of many outputs: thousands of values live at once until the end, or
    input reads behind thousands of stores, cost gcc's register allocator and alias analysis
    super-linear time; the outputs must not alias the inputs, as the header states)."""
    stream = fn.streamed
    names = {}
    lines = []
    stores = {}                     # node -> the output elements it is stored to
    flat = _stored_elements(fn)
    for j, k in enumerate(fn.outs):
        stores.setdefault(k, []).append(flat[j])
    batch, early = batch_early
    slot = {a: i for i, a in enumerate(batch)}
    fused = fusions(fn)
    folded = {p for _, p, _ in fused.values()}

    def emit(k):
        if k in names:              # an input, read first with `stream`
            return
        define(k)
        if stream:
            lines.extend((f"{out} = {names[k]};", None) for out in stores.get(k, ()))

    def define(k):
        n = fn.nodes[k]
        op = n[0]
        if op == "in":
            names[k] = f"{fn.inputs[n[1]][0]}[{n[2]}]"
            if stream:
                lines.append((f"const double v{k} = {names[k]};", None))
                names[k] = f"v{k}"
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
        lines.append((f"{ctype} {name} = {expr};", None))
        names[k] = name

    lines.extend((f"double {c_identifier(name, 'outputs', mixed_case=True)}[{rows * lanes(cols)}] = {{0.0}};", doc)
                 for name, rows, cols, doc in fn.scratch)
    if stream:                      # the inputs first
        for k, n in enumerate(fn.nodes):
            if n[0] == "in":
                emit(k)
    if batch:
        for k in sorted(early):
            emit(k)
        nl = lanes(len(batch))
        xs = ", ".join([names[a] for a in batch] + ["0.0"] * (nl - len(batch)))
        lines.append((f"double trig_x[{nl}] = {{{xs}}}, trig_s[{nl}], trig_c[{nl}];",
                      f"sin/cos of {len(batch)} angles"))
        lines.append((f"{robot}_sincos_{nl}(trig_x, trig_s, trig_c);", None))
    for k in range(len(fn.nodes)):
        if k not in early or not batch:
            emit(k)
    if not stream:
        lines.extend((f"{out} = {names[k]};", None) for out, k in zip(flat, fn.outs))
    for p in fn.products:
        lines.extend(product(p))
    if not fn.nodes and not fn.outs:
        lines.append(("(void)0;", None))
    # inputs a function never reads (e.g. qd of a robot whose C-matrix is zero) are marked used
    read = {n[1] for n in fn.nodes if n[0] == "in"}
    unused = [(f"(void){name};", None) for i, (name, _, _) in enumerate(fn.inputs) if i not in read]
    return [(c_code(code), c_comment(note) if note else None) for code, note in unused + lines]


def _stored_elements(fn: ir.Function) -> list:
    """The C element each of fn.outs is stored to: output k as name[k], scratch element (r, c) as
    name[r stride + c], the rows of a scratch block padded to whole vectors (`lanes`) and the padding
    left at the zero the declaration gives it."""
    cols = {name: c for name, _, c, _ in fn.scratch}
    out = []
    for name, size in fn.stored():
        c = cols.get(name, size)
        out += [f"{name}[{i // c * lanes(c) + i % c if name in cols else i}]" for i in range(size)]
    return out


def product(p: ir.Product) -> list:
    """[(statement, comment)] of the loops of `p` (ir.Product): row i of the result accumulated in a
    local vector of b's padded row width, one contiguous loop per term of the sum (written out: with a
    loop over j, gcc kept the accumulator scalar and REDIESTRO's forward_dynamics_derivatives ran
    slower than with the straight-line solves)."""
    a, b, out = (c_identifier(x, "outputs", mixed_case=True) for x in (p.a, p.b, p.out))
    w = lanes(p.cols)
    factor = "" if abs(p.scale) == 1.0 else f"{literal(abs(p.scale))} * "
    first, macro = ("", "RDM_FMA") if p.scale > 0 else ("-", "RDM_FNMA")
    lines = [("{", f"{out} = {literal(p.scale)} {a} {b}: {p.rows} x {p.inner} times {p.inner} x {p.cols}"),
             (f"    const double (*lhs)[{p.inner}] = (const double (*)[{p.inner}]){a};", None),
             (f"    const double (*rhs)[{w}] = (const double (*)[{w}]){b};", None),
             (f"    double (*res)[{p.cols}] = (double (*)[{p.cols}]){out};", None),
             (f"    for (int i = 0; i < {p.rows}; ++i) {{", None),
             (f"        double acc[{w}];", None)]
    for j in range(p.inner):
        x = f"lhs[i][{j}]"
        if factor:                  # the scale once per element of a, not per lane
            lines.append((f"        const double a{j} = {factor}{x};", None))
            x = f"a{j}"
        lines.append((f"        for (int k = 0; k < {w}; ++k)", None))
        lines.append((f"            acc[k] = {first}{x} * rhs[{j}][k];" if j == 0 else
                      f"            acc[k] = {macro}({x}, rhs[{j}][k], acc[k]);", None))
    return lines + [(f"        for (int k = 0; k < {p.cols}; ++k)", None), ("            res[i][k] = acc[k];", None),
                    ("    }", None), ("}", None)]


def _arguments(direction: str, args: list) -> list:
    """The header's documentation line of each argument."""
    return [c_comment(f"{direction:<3s} {c_identifier(n, direction + 'puts', mixed_case=True):<7s} [{s}] {d}") for n, s, d in args]


def _theta_lines(theta) -> list:
    """The header's lines of the base inertial parameters: index, name, value for the description."""
    if theta is None:
        return []
    return [c_comment(f"theta[{k}] {name} = {v:.17g}") for k, (name, v) in enumerate(zip(theta["names"], theta["values"]))]


def render(robot: str, functions: list, specs: dict, meta: dict) -> tuple[str, str]:
    """Return (header, source) text for a list of optimised IR functions. `meta["source"]` is the
    description's path: only its base name reaches the C, so the output does not depend on where
    the files live."""
    robot = c_identifier(robot)
    fs, sizes = [], set()
    for fn in functions:
        batch_early = trig_batch(fn)
        if batch_early[0]:
            sizes.add(lanes(len(batch_early[0])))
        short = c_identifier(fn.name[len(robot) + 1:], "functions")
        _refuse_nonfinite(fn, short)
        spec = specs[short]
        fs.append({
            "name": short, "symbol": c_code(f"{robot}_{short}"), "doc": c_comment(fn.doc),
            "thesis": c_comment(spec.thesis), "params": params(fn),
            "arguments": _arguments("in", fn.inputs) + _arguments("out", fn.outputs),
            "body": body(fn, robot, batch_early)})
    ctx = {"level": meta["level"], "dof": meta["dof"], "version": c_comment(meta["version"]),
           "backend": c_identifier(meta["backend"], "backend"), "digest": c_comment(meta["digest"]),
           "source": c_comment(PurePath(meta["source"]).name), "description": c_comment(meta["description"]),
           "convention": c_identifier(meta["convention"], "convention"), "robot": robot,
           "guard": c_code(f"RDM_{robot.upper()}_H"), "dof_macro": c_code(f"{robot.upper()}_DOF"),
           "functions": fs, "sincos_sizes": sorted(sizes), "theta": _theta_lines(meta.get("base_parameters"))}
    return (TEMPLATES.get_template("header.h.j2").render(**ctx),
            TEMPLATES.get_template("source.c.j2").render(**ctx))
