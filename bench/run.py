"""`make bench`: every measurement of bench/REPORT.md in one run.

  1. the Pinocchio comparison program (compiled once, cached in bench/build/pinocchio/)
  2. rdm's kernels for every robot in robots/ (fresh generation: generation and compile time, .so size)
  3. the naive CasADi baseline of REDIESTRO (op counts, checked against rdm's kernels); op counts of
     REDIESTRO with its twists rounded to right angles (how much the general geometry costs)
  4. REDIESTRO at each optimisation level (op counts and ns of what each step buys)
  5. ns per call: one C harness (rdm, naive, levels, sin/cos floor) and the Pinocchio program on the
     same input pools, alternated over several rounds; Pinocchio's model checked against rdm first
  6. Python call overhead (rdm default API, out= path, raw cffi, pin.rnea); batches (`--only batch`: a
     10^4-row inverse_dynamics against Python loops of the per-call API and pin.rnea, workers 1, 2)
  7. scale study (synthetic chains, both back-ends under time limits, fits, ns of ID and M against n)
  8. runtime.bench.measure() if that module exists
  9. pair distances against coal's C++ (bench/coal_cpp.py: per pair kind and one REDIESTRO
     collision-avoidance step) and the collision-avoidance step ca_time_step (bench/avoidance.py)
 10. the regressor of every robot against Pinocchio's computeJointTorqueRegressor (bench/regressor.py), the
     derivatives of the dynamics against computeRNEADerivatives / computeABADerivatives (bench/derivatives.py)
 11. rdm sweep's points per second on 1 and 2 Dask workers (bench/sweep.py)
 12. bench/REPORT.md and bench/scale.png (from bench/build/results.json)

Options: --quick (few repeats, n = 3, 7 only: a smoke run), --no-scale, --no-pinocchio,
--only pairs,avoidance,regressor,derivatives,sweep,batch (just those pieces, merged into bench/build/results.json and the report).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import shutil
import sys
import time
from pathlib import Path

from . import avoidance, coal_cpp, geometry, harness, naive, pinmodel, pinocchio_cpp, pycall, regressor, report, scale
from . import batch, derivatives, sweep
from .common import BUILD, ROOT, log, machine

KEY_FUNCTIONS = ("inverse_dynamics", "mass_matrix", "bias_forces", "gravity", "coriolis", "pose_jacobian_jdot",
                 "forward_dynamics", "jacobian", "angle_axis_rates", "rr_products")


def versions() -> dict:
    import casadi
    import numpy
    import sympy
    import rdm
    return {"rdm": rdm.__version__, "casadi": casadi.__version__, "sympy": sympy.__version__,
            "numpy": numpy.__version__, "pinocchio": pinocchio_cpp.pin_version()}


def fresh_generate(model, out: Path, source: str, level=None, functions=None):
    """generate() with any earlier build of this robot removed, so generation and compile are timed."""
    from rdm.generate import generate
    for d in (out / ".builds").glob(f"{model.name}-casadi-*"):
        shutil.rmtree(d, ignore_errors=True)
    kw = {} if level is None else {"level": level}
    t = time.perf_counter()
    d = generate(model, backend="casadi", out=out, quiet=True, source=source, functions=functions, **kw)
    return d, time.perf_counter() - t


def trig_floor(n: int, path: Path) -> Path:
    """sin and cos of n joint angles, nothing else: the floor under every kernel that takes q."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#include <math.h>\n"
                    f"void trig_floor(const double *q, double *sc)\n{{\n    for (int i = 0; i < {n}; ++i) {{\n"
                    f"        sc[i] = sin(q[i]);\n        sc[{n} + i] = cos(q[i]);\n    }}\n}}\n")
    return path


def combine(rounds: list) -> dict:
    """Per kernel, the lowest of its per-round medians (best of the rounds: a round disturbed by other
    work on the machine does not count), with every round's median kept."""
    keys = set().union(*rounds)
    return {k: {"ns": min(r[k]["ns"] for r in rounds if k in r),
                "min": min(r[k]["min"] for r in rounds if k in r),
                "rounds": [r[k]["ns"] for r in rounds if k in r]} for k in keys}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.run", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few repeats, n = 3, 7: a smoke run")
    ap.add_argument("--no-scale", action="store_true")
    ap.add_argument("--no-pinocchio", action="store_true")
    ap.add_argument("--sympy-limit", type=float, default=150.0, help="seconds per sympy generation")
    ap.add_argument("--compile-limit", type=float, default=600.0,
                    help="seconds per scale-study compile (n = 30 with the derivative kernels: 20 MB of C)")
    ap.add_argument("--report-only", action="store_true", help="rewrite the report from bench/build/results.json")
    ap.add_argument("--only", type=lambda v: v.split(","), metavar="PIECES",
                    help=f"run only these pieces ({', '.join(PIECES)}), merged into the last results")
    a = ap.parse_args(argv)
    if a.report_only:
        report.write(json.loads((BUILD / "results.json").read_text()))
        return 0
    repeats, target_us, rounds = (7, 500.0, 1) if a.quick else (31, 2000.0, 3)
    if a.only:
        return only(a.only, repeats, target_us, rounds)
    t_start = time.perf_counter()
    BUILD.mkdir(parents=True, exist_ok=True)
    R = {"started": datetime.datetime.now().isoformat(timespec="seconds"), "machine": machine(),
         "versions": versions(), "repeats": repeats, "target_us": target_us, "rounds": rounds,
         "pool": harness.POOL, "quick": a.quick, "robot": "rediestro"}
    R["load_before"] = os.getloadavg()
    log(f"machine: {R['machine']['cpu']}, {R['machine']['cores']} cores; {R['machine']['cc']}; "
        f"load average {R['load_before'][0]:.2f}")

    # 1. Pinocchio program ------------------------------------------------------------------------
    pin_exe = None
    if not a.no_pinocchio:
        pb = pinocchio_cpp.Build()
        if not pb.cached:
            log(f"compiling the Pinocchio comparison once (header-only, {R['machine']['flags']}: "
                "takes a few minutes; cached afterwards)")
        pin_exe = pb.wait()
        R["pinocchio_binary"] = {"path": str(pin_exe.relative_to(ROOT)) if pin_exe.is_relative_to(ROOT) else str(pin_exe),
                                 "compiled_seconds": pb.seconds, "cmd": " ".join(pinocchio_cpp.command(pin_exe)[:-3])}
        log("Pinocchio program " + (f"compiled in {pb.seconds:.0f} s" if pb.seconds else "cached"))

    # 2. every robot of robots/ ---------------------------------------------------------------------
    from rdm.loader import Robot
    from rdm.model import load_model
    gen_out = BUILD / "gen"
    R["robots"] = {}
    robots = {}
    for path in sorted((ROOT / "robots").glob("*.yaml")):
        model = load_model(path)
        log(f"generating {model.name} ({model.dof} dof, casadi back-end, fresh)")
        d, wall = fresh_generate(model, gen_out, str(path.relative_to(ROOT)))
        man = json.loads((d / "manifest.json").read_text())
        R["robots"][model.name] = {"dof": model.dof, "wall_seconds": wall, "compile_seconds": man["compile_seconds"],
                                   "so_bytes": man["so_bytes"], "c_bytes": (d / f"{model.name}.c").stat().st_size,
                                   "level": man.get("level"), "functions": man["functions"],
                                   "derive_seconds": sum(f["derive_seconds"] for f in man["functions"].values())}
        robots[model.name] = (model, d)
    model, rdir = robots["rediestro"]
    robot = Robot(model, rdir)
    n = model.dof

    # 3. naive CasADi baseline --------------------------------------------------------------------
    log("naive CasADi baseline of rediestro: SX + cse + CodeGenerator")
    nv = naive.generate(model, BUILD / "naive")
    R["naive"] = {"functions": nv["functions"], "check": naive.check_against(robot, nv["casadi"])}
    worst = max(R["naive"]["check"].values())
    log(f"naive functions agree with rdm's kernels to {worst:.1e} (relative)")
    if worst > 1e-8:
        raise RuntimeError(f"naive baseline disagrees with rdm: {R['naive']['check']}")

    log("rediestro with right-angle twists: op counts of the table's functions")
    R["geometry"] = geometry.counts(model, [f for _, f, *_ in report.OPS_ROWS])

    # 4. optimisation levels ------------------------------------------------------------------------
    from rdm.derive.chain import LEVELS, DEFAULT_LEVEL
    R["levels"] = {"descriptions": {str(k): v for k, v in LEVELS.items()}, "default": DEFAULT_LEVEL, "runs": {}}
    level_sources, level_entries = [], []
    for lv in sorted(LEVELS):
        log(f"rediestro at optimisation level {lv}: {LEVELS[lv][:60]}")
        r = scale.generate(str(ROOT / "robots" / "rediestro.yaml"), "casadi", 300.0, level=lv)
        R["levels"]["runs"][str(lv)] = r
        if r["status"] != "ok" or lv == DEFAULT_LEVEL:
            continue
        syms = [f"{model.name}_{f}" for f in KEY_FUNCTIONS]
        src = scale.extract(Path(r["dir"]) / f"{model.name}.c", syms, BUILD / "harness" / f"level{lv}.c", f"L{lv}_")
        level_sources.append(src)
        for f in KEY_FUNCTIONS:
            info = robot.manifest["functions"][f]
            level_entries.append(harness.entry(f"rdm-L{lv}", f, f"L{lv}_{model.name}_{f}", info["inputs"], info["outputs"]))

    # 5. ns per call ----------------------------------------------------------------------------------
    entries = []
    for f, info in robot.manifest["functions"].items():
        entries.append(harness.entry("rdm", f, info["symbol"], info["inputs"], info["outputs"]))
        if f in nv["functions"] and nv["functions"][f]["timed"]:
            g = nv["functions"][f]
            entries.append(harness.entry("naive", f, f"naive_{model.name}_{f}", g["inputs"], g["outputs"]))
    entries.append(harness.entry("floor", "sincos", "trig_floor", [("q", n)], [("sc", 2 * n)]))
    entries += level_entries
    exe = BUILD / "harness" / f"bench_{model.name}"
    log(f"compiling the C harness: rdm + naive + {len(level_sources)} levels ({R['machine']['flags']})")
    R["harness_compile"] = compile_times = harness.build(
        entries, [rdir / f"{model.name}.c", *nv["c"], trig_floor(n, BUILD / "harness" / "trig_floor.c"),
                  *level_sources], exe, [rdir])
    log("compiled: " + ", ".join(f"{k} {v:.1f} s" for k, v in compile_times.items()))
    pools = harness.write_pools(model, BUILD / "pools" / model.name)
    mfile = pinmodel.write(model, BUILD / "pinocchio" / f"{model.name}.txt")
    if pin_exe:
        R["pinocchio_check"] = pinocchio_cpp.check(pin_exe, model, mfile, robot)
        worst = max(R["pinocchio_check"].values())
        log(f"Pinocchio's C++ model agrees with rdm to {worst:.1e} (relative; rnea, crba, nle, g, aba, C, J, pose, Jdot qd)")
        if worst > 1e-8:
            raise RuntimeError(f"the Pinocchio model differs from rdm's: {R['pinocchio_check']}")
    c_rounds, p_rounds = [], []
    for k in range(rounds):
        log(f"timing round {k + 1}/{rounds}: C harness ({len(entries)} kernels), then Pinocchio")
        c_rounds.append(harness.run(exe, pools, repeats, target_us))
        if pin_exe:
            p_rounds.append(pinocchio_cpp.time_all(pin_exe, mfile, pools, repeats, target_us))
    R["timing"] = {f"{lab}:{name}": v for (lab, name), v in combine(c_rounds + p_rounds).items()}
    idn = R["timing"].get("rdm:inverse_dynamics", {}).get("ns")
    prn = R["timing"].get("pinocchio:rnea", {}).get("ns")
    log(f"inverse_dynamics {idn:.0f} ns" + (f", Pinocchio rnea {prn:.0f} ns: ratio {prn / idn:.2f}" if prn else ""))

    # 6. Python call overhead -----------------------------------------------------------------------
    log("Python call overhead: rdm API vs pin.rnea")
    try:
        R["python"] = pycall.measure(robot, number=2000 if a.quick else 20000, repeat=5 if a.quick else 15)
    except ImportError as e:
        R["python"] = {"error": str(e)}

    # 7. scale study --------------------------------------------------------------------------------
    if not a.no_scale:
        sizes, probes = ((3, 7), ()) if a.quick else (scale.SIZES, scale.PROBES)
        R["scale"] = scale.study(sizes, sympy_limit=a.sympy_limit, compile_limit=a.compile_limit, probes=probes)
        R["scale"]["timing"] = scale_timing(R["scale"], pin_exe, repeats, target_us, rounds)

    # 8. runtime ----------------------------------------------------------------------------------------
    try:
        from runtime.bench import measure
    except ImportError as e:
        R["runtime"] = {"absent": str(e)}
    else:
        log("runtime.bench.measure()")
        try:
            R["runtime"] = {"results": measure()}
        except Exception as e:  # noqa: BLE001  (another component: report, do not fail the benchmark)
            R["runtime"] = {"error": f"{type(e).__name__}: {e}"}

    # 9. collision avoidance: pair distances against coal, the CA step -------------------------------------
    pieces(R, [p for p in PIECES if p not in ("regressor", "derivatives") or not a.no_pinocchio], repeats, target_us,
           rounds)

    R["total_seconds"] = time.perf_counter() - t_start
    R["load_after"] = os.getloadavg()
    (BUILD / "results.json").write_text(json.dumps(R, indent=1, default=str))
    md = report.write(R)
    log(f"wrote {md.relative_to(ROOT)} and bench/scale.png in {R['total_seconds'] / 60:.1f} min")
    return 0


PIECES = ("avoidance", "pairs", "regressor", "derivatives", "sweep", "batch")   # in this order: the CA step's recorded run gives the pairs' REDIESTRO step


def pieces(R: dict, names, repeats: int, target_us: float, rounds: int):
    """The separate pieces into R: 'avoidance' (bench.avoidance.measure), 'pairs' (bench.coal_cpp.measure,
    with the recorded REDIESTRO step when the CA run is available), 'regressor' (bench.regressor.measure)."""
    step = None
    if "avoidance" in names or "pairs" in names:
        log("collision avoidance: recording the REDIESTRO run of bench/avoidance.py")
        try:
            rec = avoidance.record()
            st = avoidance.step_set(rec)
            step = {"rediestro-step": st, "rediestro-near": avoidance.near_set(rec, st)}
        except Exception as e:  # noqa: BLE001  (another component: report, do not fail the benchmark)
            rec, err = None, f"{type(e).__name__}: {e}"
            log(f"no collision-avoidance run: {err}")
            if "avoidance" in names:
                R["avoidance"] = {"error": err}
    if "avoidance" in names and rec is not None:
        R["avoidance"] = avoidance.measure(rec, repeats=max(1, rounds) * 3, log=log)
    if "pairs" in names:
        R["pairs"] = coal_cpp.measure(repeats, target_us, rounds, step, log=log)
    if "sweep" in names:                           # rdm sweep's points per second (bench/sweep.py)
        try:
            R["sweep"] = sweep.measure(log=log)
        except Exception as e:  # noqa: BLE001  (another component: report, do not fail the benchmark)
            R["sweep"] = {"error": f"{type(e).__name__}: {e}"}
    if "batch" in names:                           # batch calls against per-call loops (bench/batch.py)
        try:
            R["batch"] = batch.measure(log=log)
        except Exception as e:  # noqa: BLE001  (another component: report, do not fail the benchmark)
            R["batch"] = {"error": f"{type(e).__name__}: {e}"}
    if "derivatives" in names:
        R["derivatives"] = derivatives.measure(repeats, target_us, rounds)
    if "regressor" in names:
        R["regressor"] = regressor.measure(repeats, target_us, rounds)
        for name, g in R["regressor"].items():     # the op-count table's row (the same derivation)
            if name in R.get("robots", {}):
                R["robots"][name]["functions"]["regressor"] = g["manifest_entry"]


def only(names, repeats: int, target_us: float, rounds: int) -> int:
    """`--only`: run these pieces and merge them into bench/build/results.json (when it holds a full run,
    the report is rewritten; each piece's section says when it was measured)."""
    bad = [n for n in names if n not in PIECES]
    if bad:
        print(f"bench: --only: unknown piece {', '.join(bad)} (pieces: {', '.join(PIECES)})", file=sys.stderr)
        return 2
    path = BUILD / "results.json"
    R = json.loads(path.read_text()) if path.is_file() else {}
    pieces(R, names, repeats, target_us, rounds)
    for k in names:
        if k in R:
            R[k]["measured_at"] = datetime.datetime.now().isoformat(timespec="seconds")
    BUILD.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(R, indent=1, default=str))
    if "robots" in R:
        md = report.write(R)
        log(f"merged {', '.join(names)} into {path.relative_to(ROOT)}; wrote {md.relative_to(ROOT)}")
    else:
        sys.stdout.write("\n".join(report.pairs_section(R) + report.avoidance_section(R)
                                   + report.regressor_section(R) + report.derivatives_section(R) + report.batch_section(R)) + "\n")
    return 0


def scale_timing(S: dict, pin_exe, repeats: int, target_us: float, rounds: int) -> dict:
    """ns of inverse_dynamics and mass_matrix against n (rdm and Pinocchio), synthetic chains."""
    from rdm import synth
    out = {}
    for key, r in S["casadi"].items():
        if not key.startswith("chain") or r.get("status") != "ok" or key in S.get("probes", ()):
            continue
        n = r["dof"]
        model = synth.model(n)
        log(f"scale: timing {key} (inverse_dynamics, mass_matrix; rnea, crba)")
        names = [f"{model.name}_inverse_dynamics", f"{model.name}_mass_matrix"]
        src = scale.extract(Path(r["dir"]) / f"{model.name}.c", names, BUILD / "harness" / f"{key}.c")
        ents = [harness.entry("rdm", "inverse_dynamics", names[0], [("q", n), ("qd", n), ("qdd", n), ("wrench", 6)],
                              [("tau", n)]),
                harness.entry("rdm", "mass_matrix", names[1], [("q", n)], [("M", n * n)])]
        exe = BUILD / "harness" / f"bench_{key}"
        harness.build(ents, [src], exe)
        pools = harness.write_pools(model, BUILD / "pools" / key)
        mfile = pinmodel.write(model, BUILD / "pinocchio" / f"{key}.txt")
        check = None
        if pin_exe:
            chk = pinocchio_cpp.check(pin_exe, model, mfile, pinocchio_cpp.NumericRobot(model))
            check = max(chk["rnea vs inverse_dynamics"], chk["crba vs mass_matrix"])
            if check > 1e-8:
                raise RuntimeError(f"{key}: Pinocchio model differs from rdm's derivation: {chk}")
        rs = []
        for _ in range(rounds):
            rs.append(harness.run(exe, pools, repeats, target_us))
            if pin_exe:
                rs.append(pinocchio_cpp.time_all(pin_exe, mfile, pools, repeats, target_us, "rnea,crba"))
        res = {f"{lab}:{nm}": v for (lab, nm), v in combine(rs).items()}
        res["check"] = check
        out[key] = res
    return out


if __name__ == "__main__":
    sys.exit(main())
