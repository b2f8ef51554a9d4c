"""The optimised intermediate form: a straight-line list of assignments per function.

A `Function` is SSA: `nodes[k] = (op, *args)` where args are earlier node indices, except
``('in', arg, index)`` (an input element) and ``('const', value)``. Outputs are node indices.
Both symbolic back-ends lower into this form; `optimise` then applies the same clean-up to both
(constant folding, zero/one identities, sign propagation, global value numbering = CSE, dead-code
elimination: the basic-block optimisation of Aho, Lam, Sethi & Ullman, "Compilers", 2nd ed., 8.5), so
the printer sees one representation whatever produced it.

Non-finite inputs: the rewrites hold for real numbers, not for IEEE NaN and infinity (x - x -> 0,
0 x -> 0, 0 / x -> 0, and the derivation already drops every term an exact-zero parameter multiplies).
The generated kernels assume finite inputs. A NaN (or infinite) input element makes every output that
still reads it NaN, but an output whose dependence on it was folded away stays finite: it is then the
value the output has for every finite value of that element (tests/test_contracts.py checks this for
every function of the bundled robots). Callers that must detect bad input check it themselves (the
runtime's fault checks do).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

BINARY = {"add", "sub", "mul", "div", "lt"}
UNARY = {"neg", "sin", "cos", "sqrt"}
COMMUTATIVE = {"add", "mul"}
CALLS = {"sin", "cos", "sqrt"}


@dataclass
class Function:
    name: str
    inputs: list            # [(name, size, doc)]
    outputs: list           # [(name, size, doc)]
    nodes: list = field(default_factory=list)
    outs: list = field(default_factory=list)   # flat list of node ids, one per output element
    doc: str = ""
    selects: dict = field(default_factory=dict)  # before optimise: ('pending', j) -> (l, r, a, b) node ids
    streamed: bool = False  # the C reads the inputs first and stores each output where it is formed (`schedule`)
    scratch: list = field(default_factory=list)    # [(name, rows, cols, doc)]: local blocks the straight-line code stores
    products: tuple = ()    # outputs formed after the straight-line code, in loops (`Product`)

    def stored(self) -> list:
        """[(name, size)] of the arrays the straight-line code stores, in the order of `outs`: the outputs
        no `Product` forms, then the scratch arrays."""
        formed = {p.out for p in self.products}
        return [(n, s) for n, s, _ in self.outputs if n not in formed] + [(n, r * c) for n, r, c, _ in self.scratch]


@dataclass(frozen=True)
class Product:
    """out = scale (a b): a matrix product of row-major blocks, a (an output: its rows are read as they
    are) rows x inner, b (a scratch block, its rows padded by the printer, rdm.emit.product) inner x cols, computed
    after the straight-line code by loops the C compiler vectorises. For dense blocks (an inverse times
    a Jacobian) this is the same arithmetic in a fraction of the instructions: straight-line, every
    element reloads its operands and each sum is a chain of dependent operations."""
    out: str
    a: str
    b: str
    rows: int
    inner: int
    cols: int
    scale: float = 1.0

    def ops(self, stride: int) -> dict:
        """What the emitted loops compute over b's rows padded to `stride` (rdm.emit.product): per row
        and padded column, one product and inner - 1 fused multiply-adds; |scale| times each element
        of a where that is not 1 (a negative scale folded into the signs)."""
        terms = self.rows * self.inner * stride
        fused = terms - self.rows * stride
        scaled = self.rows * self.inner if abs(self.scale) != 1.0 else 0
        negated = self.rows * stride if self.scale < 0 else 0
        return {"add": fused + negated, "mul": terms + scaled, "fma": fused}

    def apply(self, values: dict) -> list:
        """The product on plain floats, {name: flat list} (the numeric back-end's reference)."""
        a, b = values[self.a], values[self.b]
        return [self.scale * math.fsum(a[i * self.inner + j] * b[j * self.cols + k] for j in range(self.inner))
                for i in range(self.rows) for k in range(self.cols)]


class Builder:
    """Hash-consing node factory with local algebraic simplification."""

    def __init__(self):
        self.nodes: list = []
        self.index: dict = {}

    def _add(self, node) -> int:
        k = self.index.get(node)
        if k is None:
            k = len(self.nodes)
            self.nodes.append(node)
            self.index[node] = k
        return k

    def const(self, v: float) -> int:
        v = float(v)
        if v == 0.0:
            v = 0.0           # fold -0.0
        return self._add(("const", v))

    def input(self, arg: int, i: int) -> int:
        return self._add(("in", arg, i))

    def deferred_select(self, j: int) -> int:
        """A stand-in for select j of `Function.selects` (l < r ? a : b), for a back-end that reads the
        select before its operands are built; `optimise` defines it once they are."""
        return self._add(("pending", j))

    def cval(self, k):
        n = self.nodes[k]
        return n[1] if n[0] == "const" else None

    def op(self, op, *a) -> int:
        cv = [self.cval(x) for x in a]
        if all(v is not None for v in cv) and op != "select":
            return self.const(_eval(op, cv))
        if op == "neg":
            (x,) = a
            n = self.nodes[x]
            if n[0] == "neg":
                return n[1]
            if n[0] == "mul" and self.cval(n[2]) is not None:      # -(x*c) -> x*(-c)
                return self.op("mul", n[1], self.const(-self.cval(n[2])))
            if n[0] == "sub":                                      # -(a-b) -> b-a
                return self.op("sub", n[2], n[1])
            return self._add(("neg", x))
        if op == "add":
            x, y = a
            if cv[0] == 0.0:
                return y
            if cv[1] == 0.0:
                return x
            nx, ny = self.nodes[x], self.nodes[y]
            if ny[0] == "neg":
                return self.op("sub", x, ny[1])
            if nx[0] == "neg":
                return self.op("sub", y, nx[1])
            if cv[0] is not None and cv[0] < 0:
                return self.op("sub", y, self.const(-cv[0]))
            if cv[1] is not None and cv[1] < 0:
                return self.op("sub", x, self.const(-cv[1]))
        elif op == "sub":
            x, y = a
            if cv[1] == 0.0:
                return x
            if cv[0] == 0.0:
                return self.op("neg", y)
            if x == y:
                return self.const(0.0)
            ny = self.nodes[y]
            if ny[0] == "neg":
                return self.op("add", x, ny[1])
            nx = self.nodes[x]
            if nx[0] == "neg":                                     # -a - b -> -(a+b)
                return self.op("neg", self.op("add", nx[1], y))
        elif op == "mul":
            x, y = a
            if cv[0] is not None:                                   # constant on the right
                x, y, cv = y, x, [cv[1], cv[0]]
            if cv[1] == 0.0:
                return self.const(0.0)
            if cv[1] == 1.0:
                return x
            if cv[1] == -1.0:
                return self.op("neg", x)
            nx, ny = self.nodes[x], self.nodes[y]
            if cv[1] is not None:
                if nx[0] == "neg":
                    return self.op("mul", nx[1], self.const(-cv[1]))
                if nx[0] == "mul" and self.cval(nx[2]) is not None:   # (x*c1)*c2
                    return self.op("mul", nx[1], self.const(cv[1] * self.cval(nx[2])))
                return self._add(("mul", x, y))
            if nx[0] == "neg" and ny[0] == "neg":
                return self.op("mul", nx[1], ny[1])
            if nx[0] == "neg":
                return self.op("neg", self.op("mul", nx[1], y))
            if ny[0] == "neg":
                return self.op("neg", self.op("mul", x, ny[1]))
            if x > y:
                x, y = y, x
            return self._add(("mul", x, y))
        elif op == "div":
            x, y = a
            if cv[0] == 0.0:
                return self.const(0.0)
            if cv[1] is not None:
                return self.op("mul", x, self.const(1.0 / cv[1]))
        elif op == "select":
            c, x, y = a
            if x == y:
                return x
            cc = self.cval(c)
            if cc is not None:
                return x if cc else y
        if op in COMMUTATIVE and a[0] > a[1]:
            a = (a[1], a[0])
        return self._add((op,) + tuple(a))


def _eval(op, v):
    if op == "add":
        return v[0] + v[1]
    if op == "sub":
        return v[0] - v[1]
    if op == "mul":
        return v[0] * v[1]
    if op == "div":
        return v[0] / v[1]
    if op == "neg":
        return -v[0]
    if op == "lt":
        return 1.0 if v[0] < v[1] else 0.0
    return getattr(math, op)(v[0])


def optimise(fn: Function) -> Function:
    """Rebuild `fn` through the simplifying Builder (CSE by value numbering), keeping only live nodes."""
    b = Builder()
    memo: dict = {}

    def visit(k):
        if k in memo:
            return memo[k]
        stack = [k]
        while stack:
            top = stack[-1]
            n = fn.nodes[top]
            if n[0] in ("in", "const"):
                memo[top] = b.input(n[1], n[2]) if n[0] == "in" else b.const(n[1])
                stack.pop()
                continue
            deps = fn.selects[n[1]] if n[0] == "pending" else n[1:]
            pending = [x for x in deps if x not in memo]
            if pending:
                stack.extend(pending)
                continue
            if n[0] == "pending":      # l < r ? a : b, defined after the nodes that read it
                l, r, x, y = (memo[d] for d in deps)
                memo[top] = b.op("select", b.op("lt", l, r), x, y)
            else:
                memo[top] = b.op(n[0], *[memo[x] for x in n[1:]])
            stack.pop()
        return memo[k]

    outs = [visit(k) for k in fn.outs]
    # second pass: dead-code elimination and topological order (Builder may leave unused nodes)
    return _scheduled(replace(fn, nodes=b.nodes, outs=outs, selects={}), range(len(outs)))


def schedule(fn: Function, first) -> Function:
    """`fn` streamed: its nodes in the order a depth-first walk from the outputs at positions `first`
    (then the rest) needs them, the order the emitted C computes in, each output stored where it is
    formed (rdm.emit.body), so values one group of outputs needs die before the next group is begun
    (the operations of an optimised `fn` are kept)."""
    first = list(first)
    seen = set(first)
    return replace(_scheduled(fn, first + [j for j in range(len(fn.outs)) if j not in seen]), streamed=True)


def _scheduled(fn: Function, positions) -> Function:
    """Dead-code elimination and topological order: the nodes the outputs need, post-order of a
    depth-first walk from the outputs at `positions`, in that order."""
    live: dict = {}
    order: list = []

    def mark(k):
        stack = [(k, False)]
        while stack:
            top, done = stack.pop()
            if top in live:
                continue
            if done:
                live[top] = len(order)
                order.append(top)
                continue
            stack.append((top, True))
            n = fn.nodes[top]
            if n[0] not in ("in", "const"):
                stack.extend((x, False) for x in reversed(n[1:]) if x not in live)

    for j in positions:
        mark(fn.outs[j])
    nodes = []
    for k in order:
        n = fn.nodes[k]
        nodes.append(n if n[0] in ("in", "const") else (n[0],) + tuple(live[x] for x in n[1:]))
    return replace(fn, nodes=nodes, outs=[live[k] for k in fn.outs], selects={}, streamed=False)
