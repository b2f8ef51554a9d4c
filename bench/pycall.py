"""One inverse_dynamics call from Python: rdm's default API (numpy in, new array out), its zero-copy
`out=` path, the raw cffi function, and Pinocchio's Python `pin.rnea` on the same robot, in one run."""
from __future__ import annotations

import statistics
import timeit

import numpy as np

from . import pinmodel




def measure(robot, number: int = 20000, repeat: int = 15, seed: int = 3) -> dict:
    import pinocchio as pin
    n = robot.n
    rng = np.random.default_rng(seed)
    q, qd, qdd = (rng.uniform(-1, 1, n) for _ in range(3))
    pm, _ = pinmodel.pin_model(robot.model)
    pd = pm.createData()
    tau = np.empty(n)
    w = np.zeros(6)
    ffi, cfun = robot.ffi, getattr(robot.lib, robot.manifest["functions"]["inverse_dynamics"]["symbol"])
    ptr = [ffi.cast("double *", a.ctypes.data) for a in (q, qd, qdd, w, tau)]
    err = float(np.max(np.abs(robot.inverse_dynamics(q, qd, qdd) - pin.rnea(pm, pd, q, qd, qdd))))
    rows = {
        "rdm default: robot.inverse_dynamics(q, qd, qdd)": lambda: robot.inverse_dynamics(q, qd, qdd),
        "rdm zero-copy: robot.inverse_dynamics(q, qd, qdd, w, out=tau)":
            lambda: robot.inverse_dynamics(q, qd, qdd, w, out=tau),
        "rdm raw cffi: lib.<robot>_inverse_dynamics(pointers)": lambda: cfun(*ptr),
        "pinocchio: pin.rnea(model, data, q, qd, qdd)": lambda: pin.rnea(pm, pd, q, qd, qdd),
    }
    for f in rows.values():     # warm up
        for _ in range(1000):
            f()
    per = {k: [] for k in rows}
    for _ in range(repeat):          # interleaved, so a frequency drift hits every row alike
        for k, f in rows.items():
            per[k].append(timeit.timeit(f, number=number) / number * 1e9)
    out = {k: {"ns": statistics.median(v), "min": min(v)} for k, v in per.items()}
    return {"rows": out, "max_abs_diff": err, "number": number, "repeat": repeat}
