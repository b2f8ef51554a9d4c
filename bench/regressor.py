"""The generated Slotine-Li regressor against Pinocchio's C++ computeJointTorqueRegressor, every robot
of robots/ (`python -m bench.run --only regressor`, and part of a full run): op counts (casadi and
sympy back-ends), derive and compile seconds of a regressor-only build, ns per call of both on the
same input pools (bench/harness.py, bench/timing.h), each side checked first.

What each computes: rdm's `regressor(q, qd, qd_r, qdd_r)` is n x p over the p base parameters (the
Christoffel C, armature included: Y theta = M qdd_r + C(q, qd) qd_r + G); Pinocchio's
`computeJointTorqueRegressor(q, v, a)` is n x 10n over every body's standard parameters, with the
Newton-Euler C (the Slotine-Li form only at qd_r = qd) and no armature column.
"""
from __future__ import annotations

import json
import time

import numpy as np

from . import harness, pinmodel, pinocchio_cpp
from .common import BUILD, ROOT, log

PIN_NAME = pinocchio_cpp.NAMES["regressor"][0]
TARGET = 3.0          # issue 10: Pinocchio / rdm >= 3x in the same run


def _rdm_check(robot, full, seed: int = 7) -> float:
    """max relative |Y(q, qd, qd, qdd) theta - inverse_dynamics| at random states (the regressor-only
    build against the full build's Newton-Euler)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(5):
        q, qd, qdd = (rng.uniform(-1.5, 1.5, robot.n) for _ in range(3))
        tau = full.inverse_dynamics(q, qd, qdd)
        Y = robot.regressor(q, qd, qd, qdd)
        worst = max(worst, float(np.max(np.abs(Y @ robot.base_parameters.values - tau)) / max(1.0, np.max(np.abs(tau)))))
    return worst


def measure(repeats: int, target_us: float, rounds: int) -> dict:
    """{robot: {...}} for every robot of robots/ (module docstring)."""
    import rdm
    from rdm import opcount
    from rdm.derive.chain import chain
    from rdm.derive.functions import BY_NAME, derive
    from rdm.loader import Robot
    from rdm.model import load_model
    from rdm.symbolic import get_backend
    from .run import combine, fresh_generate
    pin_exe = pinocchio_cpp.Build().wait()
    out = {}
    for path in sorted((ROOT / "robots").glob("*.yaml")):
        model = load_model(path)
        log(f"regressor: {model.name} (regressor-only build, fresh; sympy op count; ns vs Pinocchio)")
        d, wall = fresh_generate(model, BUILD / "gen-regressor", str(path.relative_to(ROOT)), functions=["regressor"])
        man = json.loads((d / "manifest.json").read_text())
        info = man["functions"]["regressor"]
        t = time.perf_counter()
        sympy_ops = opcount.count(derive(BY_NAME["regressor"], chain(model), get_backend("sympy")))
        sympy_s = time.perf_counter() - t
        robot = Robot(model, d)
        full = rdm.load(path, out=BUILD / "gen")
        exe = BUILD / "harness" / f"regressor_{model.name}"
        harness.build([harness.entry("rdm", "regressor", info["symbol"], info["inputs"], info["outputs"])],
                      [d / f"{model.name}.c"], exe, [d])
        pools = harness.write_pools(model, BUILD / "pools" / model.name)
        mfile = pinmodel.write(model, BUILD / "pinocchio" / f"{model.name}.txt")
        chk = pinocchio_cpp.check(pin_exe, model, mfile, full)
        rdm_chk = _rdm_check(robot, full)
        if max(chk.values()) > 1e-8 or rdm_chk > 1e-8:
            raise RuntimeError(f"{model.name}: regressor check failed: rdm {rdm_chk:.1e}, Pinocchio {chk}")
        rs = []
        for _ in range(rounds):
            rs.append(harness.run(exe, pools, repeats, target_us))
            rs.append(pinocchio_cpp.time_all(pin_exe, mfile, pools, repeats, target_us, PIN_NAME))
        T = {f"{lab}:{name}": v for (lab, name), v in combine(rs).items()}
        out[model.name] = {
            "dof": model.dof, "p": len(robot.base_parameters.names), "ops": info["ops"], "ops_sympy": sympy_ops,
            "sympy_derive_seconds": sympy_s, "derive_seconds": info["derive_seconds"],
            "compile_seconds": man["compile_seconds"], "wall_seconds": wall,
            "c_bytes": (d / f"{model.name}.c").stat().st_size, "timing": T,
            "check_rdm": rdm_chk, "check_pinocchio": max(chk.values()), "manifest_entry": info,
        }
        r, pn = T["rdm:regressor"]["ns"], T[f"pinocchio:{PIN_NAME}"]["ns"]
        log(f"regressor {model.name}: {info['ops']['total']} ops, compile {man['compile_seconds']:.2f} s, "
            f"{r:.0f} ns; Pinocchio {pn:.0f} ns: ratio {pn / r:.2f}")
    return out
