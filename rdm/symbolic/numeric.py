"""Plain-float back-end: runs a derivation directly, the pure-Python evaluation the tests compare the
compiled C against. `lower` returns the output values instead of IR."""
from __future__ import annotations

import math
from contextlib import nullcontext


class NumericBackend:
    name = "numeric"

    def __init__(self, values=None):
        self.values = list(values or [])   # queued input arrays, consumed by inputs()

    def inputs(self, name, n):
        v = [float(x) for x in self.values.pop(0)]
        if len(v) != n:
            raise ValueError(f"{name}: expected {n} values, got {len(v)}")
        return v

    context = staticmethod(nullcontext)
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    sqrt = staticmethod(math.sqrt)

    @staticmethod
    def var(x):
        return x

    @staticmethod
    def select_lt(l, r, a, b):
        return a if l < r else b

    @staticmethod
    def lower(name, inputs, outputs, doc=""):
        return {n: [float(x) for x in v] for n, v, _ in outputs}
