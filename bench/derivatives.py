"""The generated derivatives of the dynamics against Pinocchio's C++ computeRNEADerivatives /
computeABADerivatives, every robot of robots/ (`python -m bench.run --only derivatives`, and part of a
full run): op counts (casadi and sympy back-ends), derive and compile seconds of a derivatives-only
build, ns per call of both on the same input pools (bench/harness.py, bench/timing.h), each side
checked first.

What each computes: rdm's `inverse_dynamics_derivatives(q, qd, qdd)` gives d tau / d q and d tau / d qd
(n x n each); Pinocchio's computeRNEADerivatives(q, v, a) gives those and d tau / d a = M.
rdm's `forward_dynamics_derivatives(q, qd, tau)` gives d qdd / d q, d qdd / d qd and M^-1;
Pinocchio's computeABADerivatives(q, v, tau) the same (M^-1's upper triangle). Both sides at wrench 0.
rdm's `tool_acceleration_derivatives(q, qd, qdd)` gives d xdd / d q and d xdd / d qd of the tool's
classical acceleration xdd = J qdd + J-dot q-dot in world axes; Pinocchio's
computeForwardKinematicsDerivatives(q, v, a) + getFrameAccelerationDerivatives(tool, LOCAL) the
spatial acceleration's in the tool frame (the conversion to rdm's form, checked, is not timed).

Layouts: both programs are linked in each of common.LAYOUTS (the same machine code, the constants
moved), since on the machine of the report one layout could make an rdm kernel 45 % slower and a
program kept its layout's time from run to run. Each round times every layout, rdm's harness then
Pinocchio's program; a kernel's figure is the median over the layouts of its best round in each.
"""
from __future__ import annotations

import json
import statistics
import time

from . import harness, pinmodel, pinocchio_cpp
from .common import BUILD, LAYOUTS, ROOT, layout_exe, log

FUNCTIONS = ("inverse_dynamics_derivatives", "forward_dynamics_derivatives", "tool_acceleration_derivatives")
PIN = {f: pinocchio_cpp.NAMES[f][0] for f in FUNCTIONS}
TARGET = 3.0          # issue 11: Pinocchio / rdm >= 3x for both dynamics derivatives on REDIESTRO, in the same run
TARGETED = FUNCTIONS[:2]


def measure(repeats: int, target_us: float, rounds: int) -> dict:
    """{robot: {...}} for every robot of robots/ (module docstring)."""
    import rdm
    from rdm import opcount
    from rdm.derive.chain import chain
    from rdm.derive.functions import BY_NAME, derive
    from rdm.model import load_model
    from rdm.symbolic import get_backend
    from .run import combine, fresh_generate
    pins = pinocchio_cpp.Build().layouts(LAYOUTS)
    pin_exe = pins[0]
    out = {}
    for path in sorted((ROOT / "robots").glob("*.yaml")):
        model = load_model(path)
        log(f"derivatives: {model.name} (derivatives-only build, fresh; sympy op count; ns vs Pinocchio)")
        d, wall = fresh_generate(model, BUILD / "gen-derivatives", str(path.relative_to(ROOT)), functions=list(FUNCTIONS))
        man = json.loads((d / "manifest.json").read_text())
        sympy_ops, sympy_s = {}, {}
        for f in FUNCTIONS:
            t = time.perf_counter()
            sympy_ops[f] = opcount.count(derive(BY_NAME[f], chain(model), get_backend("sympy")))
            sympy_s[f] = time.perf_counter() - t
        full = rdm.load(path, out=BUILD / "gen")
        exe = BUILD / "harness" / f"derivatives_{model.name}"
        harness.build([harness.entry("rdm", f, man["functions"][f]["symbol"], man["functions"][f]["inputs"],
                                     man["functions"][f]["outputs"]) for f in FUNCTIONS],
                      [d / f"{model.name}.c"], exe, [d], layouts=LAYOUTS)
        pools = harness.write_pools(model, BUILD / "pools" / model.name)
        mfile = pinmodel.write(model, BUILD / "pinocchio" / f"{model.name}.txt")
        chk = {k: v for k, v in pinocchio_cpp.check(pin_exe, model, mfile, full).items() if "Derivatives" in k}
        if len(chk) != len(FUNCTIONS) or max(chk.values()) > 1e-8:
            raise RuntimeError(f"{model.name}: derivatives check against Pinocchio failed: {chk}")
        rs = {pad: [] for pad in LAYOUTS}
        for _ in range(rounds):
            for pad in LAYOUTS:
                rs[pad].append(harness.run(layout_exe(exe, pad), pools, repeats, target_us))
                rs[pad].append(pinocchio_cpp.time_all(pins[pad], mfile, pools, repeats, target_us, ",".join(PIN.values())))
        T = over_layouts({pad: combine(r) for pad, r in rs.items()})
        out[model.name] = {
            "dof": model.dof, "ops": {f: man["functions"][f]["ops"] for f in FUNCTIONS}, "ops_sympy": sympy_ops,
            "sympy_derive_seconds": sympy_s, "derive_seconds": {f: man["functions"][f]["derive_seconds"] for f in FUNCTIONS},
            "compile_seconds": man["compile_seconds"], "wall_seconds": wall,
            "c_bytes": (d / f"{model.name}.c").stat().st_size, "timing": T, "check_pinocchio": max(chk.values()),
            "manifest_entries": {f: man["functions"][f] for f in FUNCTIONS},
        }
        for f in FUNCTIONS:
            r, pn = T[f"rdm:{f}"]["ns"], T[f"pinocchio:{PIN[f]}"]["ns"]
            log(f"derivatives {model.name} {f}: {man['functions'][f]['ops']['total']} ops, {r:.0f} ns; "
                f"Pinocchio {pn:.0f} ns: ratio {pn / r:.2f}")
    return out


def over_layouts(per_layout: dict) -> dict:
    """{label:name: timing} from {pad: run.combine(...)}: ns the median over the layouts of each
    layout's best round, `layouts` those per-layout figures, `rounds` each round's median over the
    layouts, `min` the lowest minimum seen."""
    pads = sorted(per_layout)
    out = {}
    for key in set().union(*per_layout.values()):
        ts = [per_layout[p][key] for p in pads if key in per_layout[p]]
        out[f"{key[0]}:{key[1]}"] = {
            "ns": statistics.median(t["ns"] for t in ts), "min": min(t["min"] for t in ts),
            "layouts": {p: per_layout[p][key]["ns"] for p in pads if key in per_layout[p]},
            "rounds": [statistics.median(r) for r in zip(*(t["rounds"] for t in ts))]}
    return out
