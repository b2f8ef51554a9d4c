"""sympy back-end: intermediate results become symbols (`var`), `sympy.cse` runs over the whole
assignment list, and the expression trees are lowered to IR (n-ary Add/Mul to binary ops, integer
powers to products, sign-carrying coefficients to subtraction)."""
from __future__ import annotations

import contextlib
import os
import signal
import threading
import time

import sympy as sp
from sympy.core.parameters import distribute

from .. import ir
from ..errors import RdmInputError


TIME_LIMIT_S = float(os.environ.get("RDM_SYMPY_TIME_LIMIT", "300"))


class SympyBackend:
    """Times out (one-line error, not a hang) when a derivation outgrows sympy: past
    RDM_SYMPY_TIME_LIMIT seconds (default 300) per function."""
    name = "sympy"

    def __init__(self):
        self._t0 = time.perf_counter()
        self._vars = []       # (symbol, expr) in definition order
        self._selects = []    # (placeholder, l, r, a, b)
        self._inputs = {}     # symbol -> (arg, index)

    def inputs(self, name, n):
        arg = len({a for a, _ in self._inputs.values()})
        syms = sp.symbols(f"{name}_0:{n}", real=True)
        for i, s in enumerate(syms):
            self._inputs[s] = (arg, i)
        return list(syms)

    @staticmethod
    def context():
        """sympy distributes a number over a sum (2*(a+b) -> 2a+2b), which costs an operation per
        term; the derivation runs with that switched off."""
        return distribute(False)

    sin = staticmethod(sp.sin)
    cos = staticmethod(sp.cos)
    sqrt = staticmethod(sp.sqrt)

    def _check_time(self, what):
        if time.perf_counter() - self._t0 > TIME_LIMIT_S:
            raise RdmInputError("backend", f"sympy could not finish {what} within {TIME_LIMIT_S:g} s "
                                f"(set RDM_SYMPY_TIME_LIMIT, or use --backend casadi)")

    def var(self, x):
        if len(self._vars) % 256 == 0:
            self._check_time("the derivation")
        if isinstance(x, (int, float)) or not isinstance(x, sp.Basic) or x.is_Atom:
            return x
        s = sp.Symbol(f"v{len(self._vars)}", real=True)
        self._vars.append((s, x))
        return s

    def select_lt(self, l, r, a, b):
        p = sp.Symbol(f"sel{len(self._selects)}", real=True)
        self._selects.append((p, l, r, a, b))
        return p

    def lower(self, name, inputs, outputs, doc="") -> ir.Function:
        out_exprs = [sp.sympify(x) for _, vals, _ in outputs for x in vals]
        sel_exprs = [sp.sympify(x) for s in self._selects for x in s[1:]]
        var_exprs = [e for _, e in self._vars]
        exprs = var_exprs + out_exprs + sel_exprs
        self._check_time(name)
        with _deadline(TIME_LIMIT_S - (time.perf_counter() - self._t0), name):
            repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), order="none")
        defs = dict(repl)
        for (s, _), e in zip(self._vars, reduced[:len(var_exprs)]):
            defs[s] = e
        sels = {}
        for j, (p, *_rest) in enumerate(self._selects):
            base = len(var_exprs) + len(out_exprs) + 4 * j
            sels[p] = reduced[base:base + 4]
        b = ir.Builder()
        memo: dict = {}
        lower = _Lowerer(b, memo, defs, sels, self._inputs)
        outs = [lower(e) for e in reduced[len(var_exprs):len(var_exprs) + len(out_exprs)]]
        fn = ir.Function(name, [(n, len(s), d) for n, s, d in inputs], [(n, len(v), d) for n, v, d in outputs],
                         b.nodes, outs, doc)
        return ir.optimise(fn)


@contextlib.contextmanager
def _deadline(seconds, what):
    """Interrupt a long sympy call (main thread only; elsewhere the periodic checks apply)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def expire(*_):
        raise RdmInputError("backend", f"sympy could not finish {what} within {TIME_LIMIT_S:g} s "
                            f"(set RDM_SYMPY_TIME_LIMIT, or use --backend casadi)")

    old = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, max(seconds, 1e-3))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


class _Lowerer:
    """Expression tree -> Builder nodes, iterative (trees can be deep), memoised per subexpression."""

    def __init__(self, b, memo, defs, sels, inputs):
        self.b, self.memo, self.defs, self.sels, self.inputs = b, memo, defs, sels, inputs

    def deps(self, e):
        if e.is_Symbol:
            if e in self.inputs:
                return []
            if e in self.sels:
                return list(self.sels[e])
            return [self.defs[e]]
        if e.is_Number:
            return []
        if e.is_Pow:
            return [e.base]
        return list(e.args)

    def __call__(self, root):
        stack = [root]
        while stack:
            e = stack[-1]
            if e in self.memo:
                stack.pop()
                continue
            todo = [d for d in self.deps(e) if d not in self.memo]
            if todo:
                stack.extend(todo)
                continue
            self.memo[e] = self.build(e)
            stack.pop()
        return self.memo[root]

    def build(self, e):
        b, m = self.b, self.memo
        if e.is_Symbol:
            if e in self.inputs:
                return b.input(*self.inputs[e])
            if e in self.sels:
                l, r, x, y = (m[d] for d in self.sels[e])
                return b.op("select", b.op("lt", l, r), x, y)
            return m[self.defs[e]]
        if e.is_Number:
            return b.const(float(e))
        if e.is_Add:
            pos, neg = [], []
            for t in e.args:
                c, rest = t.as_coeff_Mul()
                if c.is_negative:
                    neg.append(m[t])     # t = c*rest with c<0: lower -t and subtract it
                else:
                    pos.append(m[t])
            neg = [b.op("neg", k) for k in neg]
            acc = None
            for k in pos:
                acc = k if acc is None else b.op("add", acc, k)
            for k in neg:
                acc = b.op("neg", k) if acc is None else b.op("sub", acc, k)
            return acc
        if e.is_Mul:
            num, den = None, None
            for f in e.args:
                if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                    k = self._power(m[f.base], -int(f.exp))
                    den = k if den is None else b.op("mul", den, k)
                else:
                    k = m[f]
                    num = k if num is None else b.op("mul", num, k)
            if num is None:
                num = b.const(1.0)
            return num if den is None else b.op("div", num, den)
        if e.is_Pow:
            base = m[e.base]
            x = e.exp
            if x.is_Integer:
                p = self._power(base, abs(int(x)))
                return p if x > 0 else b.op("div", b.const(1.0), p)
            if x == sp.Rational(1, 2):
                return b.op("sqrt", base)
            if x == sp.Rational(-1, 2):
                return b.op("div", b.const(1.0), b.op("sqrt", base))
            raise NotImplementedError(f"power {e}")
        if isinstance(e, (sp.sin, sp.cos)):
            return b.op(type(e).__name__, m[e.args[0]])
        if isinstance(e, sp.StrictLessThan):
            return b.op("lt", m[e.args[0]], m[e.args[1]])
        raise NotImplementedError(f"cannot lower {type(e).__name__}: {e}")

    def _power(self, k, n):
        b = self.b
        result, base = None, k
        while n:
            if n & 1:
                result = base if result is None else b.op("mul", result, base)
            n >>= 1
            if n:
                base = b.op("mul", base, base)
        return result
