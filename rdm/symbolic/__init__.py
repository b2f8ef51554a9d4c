"""Symbolic back-ends behind one tiny interface, so each derivation is written once.

A back-end provides: ``inputs(name, n)``, ``sin``, ``cos``, ``sqrt``, ``var(x)`` (name an
intermediate result: Khalil's "intermediate variable"), ``select_lt(l, r, a, b)`` (``l < r ? a : b``), ``context()`` (entered around a derivation)
and ``lower(name, inputs, outputs, doc)`` which applies the engine's own common-subexpression
elimination and lowers the result into `rdm.ir.Function`. Python floats pass through every derivation
untouched, so constants are folded in double precision before an engine sees them.
"""
from __future__ import annotations

BACKENDS = ("casadi", "sympy", "numeric")


def get_backend(name: str):
    if name == "casadi":
        from .casadi_backend import CasadiBackend
        return CasadiBackend()
    if name == "sympy":
        from .sympy_backend import SympyBackend
        return SympyBackend()
    if name == "numeric":
        from .numeric import NumericBackend
        return NumericBackend()
    raise ValueError(f"unknown backend {name!r} (choose from {', '.join(BACKENDS)})")
