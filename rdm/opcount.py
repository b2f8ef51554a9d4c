"""Operation counts measured on the emitted C text (the figures in manifest.json and the report).

add = binary + and - plus unary minus; mul = * and /; calls counted by name, and the batched
`<robot>_sincos_N` helper as the sines and cosines it computes (its polynomial kernels are the
implementation of sin/cos, listed apart like libm's); a fused multiply-add (`RDM_FMA`, `RDM_FMS`,
`RDM_FNMA`) as one of each (and counted apart as `fma`). Parenthesised negative literals are constants,
not operations.
"""
from __future__ import annotations

import re

_FUNC = re.compile(r"^void (\w+)\((.*?)\)\n\{\n(.*?)^\}", re.S | re.M)
_NEG_LITERAL = re.compile(r"\(-[0-9.][0-9.eE+-]*\)")
_CALL = re.compile(r"\b(sin|cos|sqrt|tan|exp|log|fabs|pow)\(")
_BINARY = re.compile(r"(?<=[\w\])]) ([-+*/]) ")
_FMA = re.compile(r"\bRDM_FN?M[AS]\(")
_BATCH = re.compile(r"/\* sin/cos of (\d+) angles \*/")


def count_source(c_text: str) -> dict:
    """{symbol: {'add', 'mul', 'total', 'fma', 'calls': {...}, 'cmp', 'lines'}} for every function in a C file."""
    out = {}
    for name, _, body in _FUNC.findall(c_text):
        add = mul = cmp = fma = 0
        calls: dict = {}
        for line in body.splitlines():
            batch = _BATCH.search(line)
            if batch:                      # the vectorised sin/cos helper: k sines and k cosines
                k = int(batch.group(1))
                calls["sin"] = calls.get("sin", 0) + k
                calls["cos"] = calls.get("cos", 0) + k
                line = line[:batch.start()]
            if "=" not in line:
                continue
            rhs = _NEG_LITERAL.sub("0", line.split("=", 1)[1])
            for op in _BINARY.findall(rhs):
                if op in "+-":
                    add += 1
                else:
                    mul += 1
            add += len(re.findall(r"(?:^|[=(,?:]) ?-(?=[\w(])", rhs.strip()))
            k = len(_FMA.findall(rhs))
            fma += k
            add += k
            mul += k
            cmp += rhs.count(" < ")
            for c in _CALL.findall(rhs):
                calls[c] = calls.get(c, 0) + 1
        out[name] = {"add": add, "mul": mul, "total": add + mul, "fma": fma, "calls": calls, "cmp": cmp,
                     "lines": body.count("\n")}
    return out
