"""bench/REPORT.md and bench/scale.png from the results dict of bench.run (bench/build/results.json).
Every number printed here was measured in that run; the only constants are the issue's reference
points (thesis Table A-2 and E-2, targets)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from rdm.report import thesis_text, thesis_total

from .common import BENCH, BUILD

# (row, rdm function, thesis Table A-2 total, as printed, op target of issue 3); Table A-2 is rdm.report's
OPS_ROWS = [(label, f, thesis_total(f), thesis_text(f), target) for label, f, target in (
    ("inverse dynamics", "inverse_dynamics", 575),
    ("inertia matrix", "mass_matrix", 650),
    ("Coriolis + gravity + external force", "bias_forces", 520),
    ("gravity vector", "gravity", 190),
    ("Coriolis C q̇", "coriolis", 510),
    ("pose + Jacobian + J̇q̇", "pose_jacobian_jdot", 450),
    ("angle-axis → ω, ω̇", "angle_axis_rates", 175),
    ("redundancy-resolution products", "rr_products", 300),
)]
OTHER_OPS = ("forward_kinematics", "jacobian", "jacobian_dot_qd", "coriolis_matrix", "forward_dynamics", "regressor")
# (rdm function, Pinocchio timing name, target ratio Pinocchio / rdm)
TIME_ROWS = [
    ("inverse_dynamics", "rnea", 6), ("mass_matrix", "crba", 4), ("bias_forces", "nonLinearEffects", 6),
    ("gravity", "computeGeneralizedGravity", 6), ("pose_jacobian_jdot", "fk_acc_jacobians", 6),
    ("forward_dynamics", "aba", 5), ("jacobian", "computeFrameJacobian", 4),
    ("forward_kinematics", "fk_frame", None), ("coriolis_matrix", "computeCoriolisMatrix", None),
]                                   # the regressor: its own section (regressor_section, every robot)
E2 = [("RR (redundancy resolution)", "rr_products", 4.4), ("FK (pose, Jacobian, J̇q̇)", "pose_jacobian_jdot", 4.2),
      ("ID (inverse dynamics)", "inverse_dynamics", 4.4)]
SCALE_FUNCS = ("inverse_dynamics", "mass_matrix", "gravity", "bias_forces", "pose_jacobian_jdot",
               "forward_dynamics", "coriolis_matrix")


def _short(cmd):
    """Site-packages paths shortened for the report."""
    import re
    return re.sub(r"-I\S*/site-packages/", "-I<site-packages>/", re.sub(r"-I\S*/bench\b", "-Ibench", cmd))


def _ops(o):
    return f"**{o['total']}** ({o['add']} + {o['mul']})"


def _trig(o):
    c = o.get("calls", {})
    return "/".join(str(c.get(k, 0)) for k in ("sin", "cos")) + (f", {c['sqrt']} sqrt" if c.get("sqrt") else "")


def _yes(ok):
    return "yes" if ok else "**no**"


def _ns(x):
    if x is None:
        return "—"
    return f"{x:.0f}" if x >= 99.5 else f"{x:.1f}"


def _t(T, key):
    v = T.get(key)
    return v["ns"] if v else None


def machine_section(R):
    m, v = R["machine"], R["versions"]
    return ["## Machine", "",
            f"- CPU: {m['cpu']}, {m['cores']} cores (SIMD: {', '.join(m['simd']) or 'none reported'}), "
            f"Linux {m['kernel']}",
            f"- C compiler: {m['cc']}; C++ compiler: {m['cxx']}; flags for every timed kernel: `{m['flags']}`",
            f"- Python {m['python']}; rdm {v['rdm']}, CasADi {v['casadi']}, sympy {v['sympy']}, numpy {v['numpy']}, "
            f"Pinocchio {v['pinocchio']} (PyPI `pin`, header-only C++)",
            f"- run started {R['started']}, took {R.get('total_seconds', 0) / 60:.1f} min"
            + (" (**--quick**: few repeats, small scale study)" if R.get("quick") else "")
            + (f"; 1-min load average {R['load_before'][0]:.2f} before, {R['load_after'][0]:.2f} after (other work on "
               "the machine shows up as noise in the ns figures)" if R.get("load_before") and R.get("load_after") else ""),
            ""]


def ops_section(R):
    rob = R.get("robot", "rediestro")
    rd = R["robots"][rob]["functions"]
    nv = R["naive"]["functions"]
    lv = R.get("levels", {}).get("runs", {})
    l0 = lv.get("0", {}).get("functions") if lv.get("0", {}).get("status") == "ok" else None
    sy = R.get("scale", {}).get("sympy", {}).get(rob, {})
    sy = sy.get("functions") if sy.get("status") == "ok" else None
    level = R["robots"][rob].get("level")
    out = [f"## Operation counts ({rob}, {R['robots'][rob]['dof']} dof)", "",
           "Counted on the emitted C (rdm: `rdm.opcount`, the manifest's numbers; naive CasADi: the instruction "
           "list of the `cse`'d SX function, i.e. what its generated C executes). total (add + mul); add = "
           "add + sub + neg, mul = mul + div; sin/cos/sqrt listed apart.", "",
           f"| function | thesis RDM (Table A-2) | naive CasADi | rdm level 0 (plain) | rdm casadi (level {level}) "
           "| rdm sympy | fused (rdm) | sin/cos (rdm) | target | met? | rdm / thesis |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, f, thesis, printed, target in OPS_ROWS:
        o = rd[f]["ops"]
        out.append(f"| {label} (`{f}`) | {printed} | {_ops(nv[f]['ops']) if f in nv else '—'} | "
                   f"{_ops(l0[f]['ops']) if l0 else '—'} | {_ops(o)} | {_ops(sy[f]['ops']) if sy else '—'} | "
                   f"{o.get('fma', '—')} | {_trig(o)} | ≤ {target} | {_yes(o['total'] <= target)} | "
                   f"{o['total'] / thesis:.2f} |")
    met = sum(rd[f]["ops"]["total"] <= t for _, f, _, _, t in OPS_ROWS)
    out += ["", f"Op-count targets met: **{met} of {len(OPS_ROWS)}**. *fused*: how many of rdm's add + mul pairs "
            "the C writes as one fused multiply-add (`RDM_FMA`, C99 `fma()` where the target has it; counted "
            "above as one add and one mul, so a kernel issues total − fused arithmetic instructions)."]
    if "jacobian" in rd:
        rr, jac = rd["rr_products"]["ops"]["total"], rd["jacobian"]["ops"]["total"]
        out[-1] += (f" `rr_products` also computes J from q, as its signature asks: without the {jac} operations of "
                    f"`jacobian` the products cost {rr - jac}, against the thesis' 434 given J.")
    out.append("")
    out += geometry_rows(R, rd)
    ex = [("mass_matrix_id_columns", "inertia matrix as n inverse-dynamics columns"),
          ("mass_matrix_spatial", "inertia matrix by a 6×6 spatial-algebra CRBA")]
    notes = [f"{d}: {nv[k]['ops']['total']}" for k, d in ex if k in nv]
    if notes:
        out += ["Other naive variants (op count only): " + "; ".join(notes) + ". The naive inverse dynamics and "
                "bias forces include the tool wrench (rotated down the chain, as rdm's do), which the issue's "
                "≈ 1125 / ≈ 1080 reference points appear to leave out.", ""]
    out += ["Other functions (no thesis figure):", "",
            "| function | naive CasADi | rdm level 0 | rdm | sin/cos (rdm) |", "|---|---|---|---|---|"]
    for f in (f for f in OTHER_OPS if f in rd):
        out.append(f"| `{f}` | {_ops(nv[f]['ops']) if f in nv else '—'} | {_ops(l0[f]['ops']) if f in (l0 or {}) else '—'} | "
                   f"{_ops(rd[f]['ops'])} | {_trig(rd[f]['ops'])} |")
    out.append("")
    return out


def geometry_rows(R, rd):
    """The same generator on REDIESTRO with right-angle twists (bench/geometry.py)."""
    G = R.get("geometry")
    if not G:
        return []
    out = ["What REDIESTRO's general twists cost: the same generator on the same arm with every twist rounded "
           f"to a right angle ({', '.join(f'{a:g}' for a in G['twists_deg'])} deg; lengths, offsets, full inertia "
           "tensors and tool unchanged; op counts only). With right angles, Rx(α) is a signed permutation and "
           "the twist rotations of every recursion vanish; SYMORO+'s quoted 472–578 (M) and 722 (C q̇ + G + "
           "wrench + friction) are for arms of that kind.", "",
           "| function | rdm, REDIESTRO (twists as built) | rdm, right-angle twists | target | met (right angles)? |",
           "|---|---|---|---|---|"]
    for label, f, _, _, target in OPS_ROWS:
        if f in G:
            out.append(f"| {label} | {rd[f]['ops']['total']} | {G[f]['total']} | ≤ {target} | "
                       f"{_yes(G[f]['total'] <= target)} |")
    return out + [""]


def levels_section(R):
    L = R.get("levels")
    if not L or not L.get("runs"):
        return []
    T = R.get("timing", {})
    keys = sorted(L["runs"], key=int)
    out = [f"## What each optimisation step buys ({R.get('robot', 'rediestro')}, casadi back-end)", ""]
    out += [f"- level {k}: {L['descriptions'][k]}" for k in keys]
    out += ["", "Cells: ops / ns per call (same harness, same run).", "",
            "| function | " + " | ".join(f"level {k}" for k in keys) + " |", "|---|" + "---|" * len(keys)]
    for _, f, *_ in OPS_ROWS:
        cells = []
        for k in keys:
            r = L["runs"][k]
            if r.get("status") != "ok":
                cells.append(r.get("status", "—"))
                continue
            lab = "rdm" if int(k) == L["default"] else f"rdm-L{k}"
            cells.append(f"{r['functions'][f]['ops']['total']} / {_ns(_t(T, f'{lab}:{f}'))}")
        out.append(f"| `{f}` | " + " | ".join(cells) + " |")
    out.append("")
    return out


def timing_section(R):
    T = R.get("timing", {})
    out = [f"## Speed ({R.get('robot', 'rediestro')}): ns per call, one run", "",
           f"C harness (`bench/timing.h`) and the Pinocchio program share the loop and the input pools: "
           f"{R['pool']} random input sets cycled, one output element per call summed into a volatile sink, "
           f"calls per repeat calibrated to ~{R['target_us'] / 1000:g} ms, median of {R['repeats']} repeats, "
           f"best of {R['rounds']} alternating rounds (harness, then Pinocchio; the lowest round median counts, so a round "
           "disturbed by other work on the machine does not). Each kernel is its own translation unit (a real call). "
           "rdm's kernels take the tool wrench as well (Pinocchio's `rnea`/`nonLinearEffects` do not).", "",
           "| rdm function | rdm ns | naive CasADi ns | naive / rdm | Pinocchio | Pinocchio ns | Pinocchio / rdm "
           "| target | met? |", "|---|---|---|---|---|---|---|---|---|"]
    from .pinocchio_cpp import NAMES
    met = total = 0
    for f, p, target in TIME_ROWS:
        r, nv, pn = _t(T, f"rdm:{f}"), _t(T, f"naive:{f}"), _t(T, f"pinocchio:{p}")
        ratio = pn / r if (pn and r) else None
        ok = "—"
        if target and ratio is not None:
            total += 1
            met += ratio >= target
            ok = _yes(ratio >= target)
        out.append(f"| `{f}` | {_ns(r)} | {_ns(nv)} | {f'{nv / r:.2f}' if nv and r else '—'} | "
                   f"{NAMES.get(f, (p, p))[1]} | {_ns(pn)} | {f'**{ratio:.2f}×**' if ratio else '—'} | "
                   f"{f'≥ {target}×' if target else '—'} | {ok} |")
    out += ["", f"Speed targets met: **{met} of {total}**." if total else "Pinocchio not timed in this run.", ""]
    rest = [f for f in ("coriolis", "jacobian_dot_qd", "angle_axis_rates", "rr_products")]
    out += ["| rdm function (no Pinocchio counterpart timed) | rdm ns | naive CasADi ns |", "|---|---|---|"]
    out += [f"| `{f}` | {_ns(_t(T, f'rdm:{f}'))} | {_ns(_t(T, f'naive:{f}'))} |" for f in rest]
    fl = _t(T, "floor:sincos")
    if fl:
        n = R["robots"][R.get("robot", "rediestro")]["dof"]
        out += ["", f"Floor: libm's sin and cos of the {n} joint angles alone take **{_ns(fl)} ns** "
                f"({_ns(fl / (2 * n))} ns per sin or cos) -- what libm-based code (the naive CasADi kernels, Pinocchio's joint models) pays in every "
                "kernel that takes q; rdm's kernels compute them in one call of the vectorisable "
                "`<robot>_sincos_N` helper instead (fdlibm's kernels, see rdm/templates/source.c.j2)."]
    chk = R.get("pinocchio_check")
    if chk:
        out += ["", "Equal work: Pinocchio's C++ model (built from the YAML numbers by `bench/pinmodel.py`) against "
                "rdm's kernels at one random state, largest relative difference: "
                + "; ".join(f"{k} {v:.1e}" for k, v in chk.items()) + "."]
    pb = R.get("pinocchio_binary")
    if pb:
        out += ["", f"Pinocchio program: `{pb['path']}`, built with `{_short(pb['cmd'])}`"
                + (f" in {pb['compiled_seconds']:.0f} s (this run)" if pb.get("compiled_seconds") else " (cached)") + "."]
    out.append("")
    return out


def python_section(R):
    P = R.get("python")
    if not P or "rows" not in P:
        return ["## Python call overhead", "", f"not measured: {P.get('error') if P else 'skipped'}", ""]
    rows = P["rows"]
    pin_key = next(k for k in rows if k.startswith("pinocchio"))
    pin_ns = rows[pin_key]["ns"]
    kernel = _t(R.get("timing", {}), "rdm:inverse_dynamics")
    out = [f"## Python call overhead ({R.get('robot', 'rediestro')} inverse dynamics, one call)", "",
           f"`timeit`, {P['number']} calls per repeat, median of {P['repeat']} interleaved repeats; the extension "
           f"is rdm's cffi build (`-O2`). Same state for both (max |Δτ| = {P['max_abs_diff']:.1e}).", "",
           "| call | ns | / pin.rnea |", "|---|---|---|"]
    for k, v in rows.items():
        out.append(f"| {k} | {_ns(v['ns'])} | {v['ns'] / pin_ns:.2f} |")
    default = next(v["ns"] for k, v in rows.items() if k.startswith("rdm default"))
    out += ["", f"Default API no slower than `pin.rnea`: **{_yes(default <= pin_ns)}** ({_ns(default)} ns against "
            f"{_ns(pin_ns)} ns)" + (f"; the C kernel alone takes {_ns(kernel)} ns (harness, -O3)." if kernel else "."), ""]
    return out


def context_section(R):
    T = R.get("timing", {})
    out = ["## Context: thesis Table E-2 (Motorola 68030)", "",
           "The thesis' 7-DOF force controller needed 19 ms per step against a 5 ms budget.", "",
           "| computation | 68030 (Table E-2) | rdm now | speed-up |", "|---|---|---|---|"]
    for label, f, ms in E2:
        ns = _t(T, f"rdm:{f}")
        out.append(f"| {label} | {ms} ms | {_ns(ns)} ns (`{f}`) | "
                   + (f"{ms * 1e6 / ns:,.0f}×" if ns else "—") + " |")
    out += ["", "### Compile time and `.so` size per robot", "",
            "Fresh generation with the casadi back-end through `rdm.generate` (cffi build, rdm's `-O2`).", "",
            "| robot | dof | C source | derive (all functions) | cffi compile | .so size |", "|---|---|---|---|---|---|"]
    for name, r in sorted(R["robots"].items()):
        out.append(f"| {name} | {r['dof']} | {r['c_bytes'] / 1024:.0f} KiB | {r['derive_seconds']:.2f} s | "
                   f"{r['compile_seconds']:.1f} s | {r['so_bytes'] / 1024:.0f} KiB |")
    hc = R.get("harness_compile", {})
    if hc:
        out += ["", "Harness compile at `-O3 -march=native`: " + ", ".join(f"{k} {v:.1f} s" for k, v in hc.items()) + "."]
    out.append("")
    return out


def scale_section(R):
    S = R.get("scale")
    if not S:
        return []
    C, Y, K, TT = S["casadi"], S["sympy"], S["compile"], S.get("timing", {})
    probes = set(S.get("probes", ()))
    keys = sorted((k for k in C if k.startswith("chain")), key=lambda k: int(k[5:])) + \
        [k for k in C if not k.startswith("chain")]
    name = lambda k: f"{k} (probe)" if k in probes else k  # noqa: E731
    out = ["## Scale: how cost grows with the arm", "",
           "Synthetic serial chains (`bench/synth.py`): n revolute joints, random twist, length and offset (general "
           "geometry), random masses, CoMs, full inertia tensors (positive definite, triangle inequality, random "
           "principal axes) and armature; REDIESTRO for reference. Op counts from the casadi back-end.", "",
           "| robot | n | " + " | ".join(f"`{f}`" for f in SCALE_FUNCS) + " | all functions |",
           "|---|---|" + "---|" * (len(SCALE_FUNCS) + 1)]
    for k in keys:
        r = C[k]
        if r.get("status") != "ok":
            out.append(f"| {name(k)} | — | {r.get('status')} |")
            continue
        fs = r["functions"]
        out.append(f"| {name(k)} | {r['dof']} | " + " | ".join(str(fs[f]["ops"]["total"]) for f in SCALE_FUNCS)
                   + f" | {sum(x['ops']['total'] for x in fs.values())} |")
    fits = S.get("fits")
    if fits:
        idf, mf = fits["inverse_dynamics"], fits["mass_matrix"]
        out += ["", "Fits over the synthetic chains" + (" (probes excluded)" if probes else "") + ":", "",
                f"- inverse dynamics: **{idf['coef'][0]:.1f} ops per joint** (ops ≈ {idf['coef'][0]:.1f} n "
                f"{idf['coef'][1]:+.0f}, R² = {idf['r2']:.5f}; log-log exponent {idf['loglog_exponent']:.2f}) — "
                f"linear: **{_yes(idf['r2'] >= 0.995 and idf['loglog_exponent'] < 1.2)}**",
                f"- mass matrix: ops ≈ **{mf['coef'][0]:.2f} n²** {mf['coef'][1]:+.1f} n {mf['coef'][2]:+.0f} "
                f"(R² = {mf['r2']:.5f}; log-log exponent {mf['loglog_exponent']:.2f}) — quadratic: "
                f"**{_yes(mf['r2'] >= 0.995 and mf['loglog_exponent'] <= 2.1)}**",
                f"- gravity: {fits['gravity']['coef'][0]:.1f} ops per joint (R² = {fits['gravity']['r2']:.5f}); "
                f"bias forces: {fits['bias_forces']['coef'][0]:.1f} ops per joint (R² = {fits['bias_forces']['r2']:.5f})"]
    out += ["", "Generation (derive + CSE + emit, all functions, own process, time-limited) and compile "
            f"(`gcc -O2`, rdm's flags, all functions, limit {S['limits']['compile']:.0f} s); ns per call from the C "
            "harness (just those kernels extracted) and the Pinocchio program:", "",
            "| robot | n | casadi generate | sympy generate | compile (-O2) | rdm ID ns | rnea ns | rnea / ID "
            "| rdm M ns | crba ns | crba / M |", "|---|---|---|---|---|---|---|---|---|---|---|"]

    def gen_cell(r, limit):
        st = r.get("status") if r else None
        if st == "ok":
            return f"{r['generate_seconds']:.1f} s"
        if st == "timeout":
            return f"> {limit:.0f} s (stopped in `{r.get('at', '?')}`)"
        if st == "skipped":
            return "not tried"
        return st or "—"

    for k in keys:
        r = C.get(k, {})
        t = TT.get(k, {})
        c = K.get(k)
        comp = (f"{c['seconds']:.1f} s" if c and c["status"] == "ok" else
                (f"> {c['limit']:.0f} s" if c else ("not tried" if k in probes else "—")))
        idn, prn = _t(t, "rdm:inverse_dynamics"), _t(t, "pinocchio:rnea")
        mn, crn = _t(t, "rdm:mass_matrix"), _t(t, "pinocchio:crba")
        if not k.startswith("chain"):        # REDIESTRO: from the main timing
            T = R.get("timing", {})
            idn, prn, mn, crn = (_t(T, "rdm:inverse_dynamics"), _t(T, "pinocchio:rnea"), _t(T, "rdm:mass_matrix"),
                                 _t(T, "pinocchio:crba"))
        out.append(f"| {name(k)} | {r.get('dof', '—')} | {gen_cell(r, S['limits']['casadi'])} | "
                   f"{gen_cell(Y.get(k), S['limits']['sympy'])} | {comp} | {_ns(idn)} | {_ns(prn)} | "
                   f"{f'{prn / idn:.2f}' if idn and prn else '—'} | {_ns(mn)} | {_ns(crn)} | "
                   f"{f'{crn / mn:.2f}' if mn and crn else '—'} |")
    c30 = C.get("chain30", {})
    if c30.get("status") == "ok":
        out += ["", f"All functions for n = 30 with CasADi: **{c30['generate_seconds']:.1f} s** "
                f"(target < 60 s: **{_yes(c30['generate_seconds'] < 60)}**)."]
    chains = [k for k in keys if k.startswith("chain")]
    dof = lambda k: int(k[5:])  # noqa: E731
    ok = [dof(k) for k in chains if Y.get(k, {}).get("status") == "ok"]
    in60 = [dof(k) for k in chains if Y.get(k, {}).get("status") == "ok" and Y[k]["generate_seconds"] < 60]
    bad = [(dof(k), Y[k]) for k in chains if Y.get(k, {}).get("status") in ("timeout", "error")]
    msg = (f"The sympy back-end stays within CasADi's 60 s budget up to n = {max(in60) if in60 else '—'}"
           f" and finishes within its {S['limits']['sympy']:.0f} s limit up to n = {max(ok) if ok else '—'}")
    if bad:
        nbad, rb = bad[0]
        msg += (f"; at n = {nbad} it " + (f"was stopped at the limit while deriving `{rb.get('at', '?')}` "
                                         "(a clear failure, not a hang)." if rb["status"] == "timeout" else "failed."))
    else:
        msg += " (every size tried)."
    out.append(msg)
    bigc = [(C[k]["dof"], K[k]) for k in keys if k in K and K[k]["status"] != "ok"]
    if bigc:
        out.append(f"Compiling all functions with rdm's `-O2` exceeded {bigc[0][1]['limit']:.0f} s at n = {bigc[0][0]} "
                   f"({C['chain' + str(bigc[0][0])]['c_bytes'] / 1e6:.1f} MB of C): at that size the C compiler, not "
                   "the derivation, is the bottleneck.")
    out += ["", "![op count and generation time against n](scale.png)", ""]
    return out


def _separately(piece) -> str:
    """Where a piece was not measured in the run described under Machine: when it was (`--only`)."""
    at = piece.get("measured_at")
    if not at:
        return ""
    return f" Measured separately ({at}, `python -m bench.run --only`), not in the run described under Machine."


PAIR_TARGET = 3.0      # issue 9: pair distances >= 3x faster than the same pairs through coal's C++


def pairs_section(R):
    P = R.get("pairs")
    if not P:
        return []
    T, chk = P["timing"], P["check"]
    out = ["## Pair distances against coal's C++ (issue 9)", "",
           f"`runtime/csrc/geometry.c`'s `geo_closest` (signed distance, critical points and direction) against "
           f"coal {P['coal_version']}'s `coal::distance` (the library of the `coal` wheel) on the very same pairs "
           "(`bench/coal_cpp.py` writes them, fixed seeds), both in C/C++ loops of `bench/timing.h` (ns per pair "
           f"or per step, median of the repeats, best of the rounds). Same flags on both sides: `{P['flags']}` "
           "(the wheel's `libcoal.so` is a CMake Release build for baseline x86-64, no AVX; our C and both timing "
           f"programs are compiled alike); ours also at `{P['native_flags']}`. Random pairs: REDIESTRO-sized "
           "primitives (radius 0.03-0.15 m, axis 0.05-0.5 m, random orientation, centres in a 1 m cube). "
           "coal: `coal::distance` with the default request (GJK/EPA tolerance 1e-6); *functor*: a prebuilt "
           "`coal::ComputeDistance` per pair (coal's fastest path); *tight*: the functor at tolerance 1e-9 "
           "(ours is exact for sphere/capsule pairs and sphere-cylinder, GJK to a 1e-13 relative gap otherwise). "
           "*rediestro-step*: all the pairs of one collision-avoidance step at the recorded steps of the next "
           "section (no cull); *rediestro-near*: the cylinder-cylinder pairs among them closer than 0.1 m "
           "(the ones no cheap bound can skip). "
           f"Ratio = the faster of coal's two default-tolerance paths / ours (`{P['flags']}`); "
           f"target ≥ {PAIR_TARGET:g}×.", "",
           "| pairs | per call | ours ns | ours native ns | coal::distance ns | coal functor ns | coal tight ns "
           "| ratio | target | met? | max abs Δd (tight, default) | in collision? differs |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    met = total = 0
    for name, info in P["sets"].items():
        r, rn, c, cf, ct = (_t(T, f"{lab}:{name}")
                            for lab in ("rdm", "rdm-native", "coal", "coal-functor", "coal-tight"))
        best = min(x for x in (c, cf) if x) if (c or cf) else None
        ratio = best / r if best and r else None
        ok = "—"
        if ratio is not None:
            total += 1
            met += ratio >= PAIR_TARGET
            ok = _yes(ratio >= PAIR_TARGET)
        k = chk.get(name, {})
        dt, dd = (k.get(x, {}).get("max_abs_diff_separated") for x in ("coal_tight", "coal"))
        diff = " ".join(f"{x:.1e}" if x is not None else "—" for x in (dt, dd))
        differs = k.get("coal_tight", {}).get("collision_answer_differs", "—")
        fail = k.get("coal_tight", {}).get("failed", 0) + k.get("coal", {}).get("failed", 0)
        out.append(f"| {name} | {info['pairs_per_call']} | {_ns(r)} | {_ns(rn)} | {_ns(c)} | {_ns(cf)} | {_ns(ct)} | "
                   f"{f'**{ratio:.2f}×**' if ratio else '—'} | ≥ {PAIR_TARGET:g}× | {ok} | {diff} m | {differs}"
                   + (f" (coal failed on {fail})" if fail else "") + " |")
    out += ["", f"Pair-distance speed targets met: **{met} of {total}**.{_separately(P)} "
            "Per call: the pairs one timed call "
            "evaluates (a set of more than one pair is one collision-avoidance step, its ns is per step). "
            "max abs Δd: coal against ours over the separated pairs; *differs*: pairs (neither touching within 1e-7) "
            "where coal at 1e-9 and ours disagree on overlap; coal failed = its EPA returned -DBL_MAX.", ""]
    b = P.get("binary")
    if b:
        out += [f"coal program: `{b['path'].split('/bench/', 1)[-1] if '/bench/' in b['path'] else b['path']}`, built "
                f"with `{_short(b['cmd'])} -lcoal`" + (f" in {b['compiled_seconds']:.0f} s (this run)"
                                                        if b.get("compiled_seconds") else " (cached)") + ".", ""]
    return out


def regressor_section(R):
    G = R.get("regressor")
    if not G:
        return []
    from .regressor import TARGET, __doc__ as what
    out = ["## The Slotine-Li regressor against Pinocchio (issue 10)", "",
           " ".join(what.split("\n\n")[1].split()) + " Each robot's regressor-only build is generated fresh "
           "(casadi, default level); ns as in the speed table (same loop, same pools, best of the rounds).", "",
           "| robot | n | p | ops casadi | ops sympy | sin/cos | derive s | compile s | rdm ns | Pinocchio ns "
           "| Pinocchio / rdm | target | met? |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    met = 0
    for name, g in G.items():
        if name == "measured_at":
            continue
        r, pn = g["timing"]["rdm:regressor"]["ns"], g["timing"][f"pinocchio:computeJointTorqueRegressor"]["ns"]
        met += pn / r >= TARGET
        out.append(f"| {name} | {g['dof']} | {g['p']} | {_ops(g['ops'])} | {_ops(g['ops_sympy'])} | {_trig(g['ops'])} | "
                   f"{g['derive_seconds']:.2f} | {g['compile_seconds']:.2f} | {_ns(r)} | {_ns(pn)} | "
                   f"**{pn / r:.2f}×** | ≥ {TARGET:g}× | {_yes(pn / r >= TARGET)} |")
    robots = [k for k in G if k != "measured_at"]
    worst = max(max(G[k]["check_rdm"], G[k]["check_pinocchio"]) for k in robots)
    out += ["", f"Regressor speed targets met: **{met} of {len(robots)}**"
            + (f" (measured {G['measured_at']})" if G.get("measured_at") else "") + ". Checked before timing: "
            "rdm's Y(q, q̇, q̇, q̈) θ and Pinocchio's regressor × its parameters (+ armature q̈) against rdm's "
            f"inverse dynamics, worst relative error {worst:.1e}. compile s: gcc on the regressor-only module "
            "(the cffi build, as `rdm generate` times it).", ""]
    return out


CA_TARGET_US = 20.0    # issue 9: one collision-avoidance step of REDIESTRO <= 20 us median


def avoidance_section(R):
    A = R.get("avoidance")
    if not A:
        return []
    out = ["## Collision-avoidance step (issue 9)", ""]
    if "error" in A:
        return out + [f"Not measured: {A['error']}.", ""]
    fr = _t(R.get("timing", {}), "rdm:link_frames")
    out += [A["setup"], "",
            f"`ca_time_step` (runtime/csrc/ca.c, the runtime's cffi build, `{A['flags']}`) times each `ca_vel_step` "
            f"call in C on the {A['steps']} recorded (q, trajectory row) inputs; {A['repeats']} passes, the one "
            f"with the lowest median counts (medians of the passes: "
            f"{', '.join(f'{x:.1f}' for x in A.get('pass_medians_us', []))} µs). {A['active_steps']} of the steps have active collision rows (mean "
            f"{A['rows_mean']:.1f}, at most {A['rows_max']}); minimum gap over the run {A['gap_min'] * 1000:.1f} mm; "
            f"{A['pairs']} pairs checked per step ({A['obstacle_pairs']} arm-obstacle, {A['self_pairs']} self).", "",
            "| quantity | median µs | p99 µs | target | met? |", "|---|---|---|---|---|",
            f"| one CA step (frames, all pairs, rows, solve) | **{A['median_us']:.2f}** | {A['p99_us']:.2f} | "
            f"≤ {CA_TARGET_US:g} µs median | {_yes(A['median_us'] <= CA_TARGET_US)} |",
            f"| the same step without obstacles and self pairs (frames, main task, JLA, W_v, solve) | "
            f"{A['no_pairs_median_us']:.2f} | {A['no_pairs_p99_us']:.2f} | — | — |"]
    if fr:
        out.append(f"| in it, the frames: `link_frames` alone (C harness above, `-O3 -march=native`) | "
                   f"{fr / 1000:.3f} | — | — | — |")
    out += [f"| pairs: the step with the rows switched off (pairs still evaluated) − the step without pairs | "
            f"{A['no_rows_median_us'] - A['no_pairs_median_us']:.2f} | — | — | — |",
            f"| rows: the step − the step with the rows switched off | {A['median_us'] - A['no_rows_median_us']:.2f} "
            "| — | — | — |"]
    P = R.get("pairs", {}).get("timing", {})
    allp, near = _t(P, "rdm:rediestro-step"), _t(P, "rdm:rediestro-near")
    if allp:
        out.append(f"| for scale: all {A['pairs']} pairs of a step by geo_closest, no cull (pairs section) | "
                   f"{allp / 1000:.2f} | — | — | — |")
    if near:
        out.append(f"| for scale: one cylinder-cylinder pair closer than 0.1 m (`rediestro-near`, pairs section) | "
                   f"{near / 1000:.2f} | — | — | — |")
    out += ["", f"Target met: {_yes(A['median_us'] <= CA_TARGET_US)}.{_separately(A)}", ""]
    return out


def runtime_section(R):
    rt = R.get("runtime", {})
    if "results" not in rt:
        why = rt.get("error") or "module `runtime.bench` not present"
        return ["## Runtime", "", f"Not measured: {why}.", ""]
    out = ["## Runtime (`runtime.bench.measure()`)", "", "| quantity | value |", "|---|---|"]

    def flat(d, pre=""):
        for k, v in d.items():
            if isinstance(v, dict):
                yield from flat(v, f"{pre}{k}.")
            else:
                yield f"{pre}{k}", v
    for k, v in flat(rt["results"] if isinstance(rt["results"], dict) else {"result": rt["results"]}):
        out.append(f"| {k} | {v:.4g} |" if isinstance(v, float) else f"| {k} | {v} |")
    out.append("")
    return out



def _loglog(ax, ticks, ylabel, title):
    import matplotlib.ticker
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(ticks)
    ax.set_xticklabels([str(x) for x in ticks])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel("joints n")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)

def plot(R, path: Path):
    S = R.get("scale")
    if not S:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.ticker
    import matplotlib.pyplot as plt
    import numpy as np
    C, Y, K = S["casadi"], S["sympy"], S["compile"]
    keys = sorted((k for k in C if k.startswith("chain") and C[k].get("status") == "ok"), key=lambda k: C[k]["dof"])
    if not keys:
        return None
    allkeys = sorted((k for k in C if k.startswith("chain")), key=lambda k: int(k[5:]))
    ns = np.array([C[k]["dof"] for k in keys])
    nall = np.array([int(k[5:]) for k in allkeys])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.8))
    for f in SCALE_FUNCS:
        a1.plot(ns, [C[k]["functions"][f]["ops"]["total"] for k in keys], "o-", label=f)
    fits = S.get("fits", {})
    xx = np.linspace(ns.min(), ns.max(), 100)
    if "inverse_dynamics" in fits:
        a1.plot(xx, np.polyval(fits["inverse_dynamics"]["coef"], xx), "k--", lw=0.8,
                label=f"ID fit {fits['inverse_dynamics']['coef'][0]:.0f}/joint")
        a1.plot(xx, np.polyval(fits["mass_matrix"]["coef"], xx), "k:", lw=0.8,
                label=f"M fit {fits['mass_matrix']['coef'][0]:.1f} n²")
    _loglog(a1, ns, "operations (add + mul)", "op count of the generated C (casadi back-end)")
    for name, D, limit, mark in (("casadi generate", C, S["limits"]["casadi"], "o-"),
                                 ("sympy generate", Y, S["limits"]["sympy"], "s-")):
        pts = [(int(k[5:]), D[k]["generate_seconds"]) for k in allkeys if D.get(k, {}).get("status") == "ok"]
        if pts:
            a2.plot(*zip(*pts), mark, label=name)
        to = [int(k[5:]) for k in allkeys if D.get(k, {}).get("status") == "timeout"]
        if to:
            a2.plot(to, [limit] * len(to), "rx", ms=10, label=f"{name.split()[0]}: limit {limit:.0f} s hit")
    pts = [(C[k]["dof"], K[k]["seconds"]) for k in keys if K.get(k, {}).get("status") == "ok"]
    if pts:
        a2.plot(*zip(*pts), "^-", label="compile all (gcc -O2)")
    to = [C[k]["dof"] for k in keys if K.get(k, {}).get("status") == "timeout"]
    if to:
        a2.plot(to, [S["limits"]["compile"]] * len(to), "kx", ms=10, label=f"compile: limit {S['limits']['compile']:.0f} s hit")
    a2.axhline(60, color="grey", lw=0.8, ls="--", label="60 s")
    _loglog(a2, nall, "seconds", "generation (all functions) and compile time")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def batch_section(R):
    from .batch import section
    return section(R, _separately(R.get("batch", {})))


def sweep_section(R):
    from .sweep import section
    return section(R)


def _spread(mine: dict, theirs: dict, what: str) -> str:
    """min-max of Pinocchio / rdm over the rounds (lists) or the layouts ({pad: ns}) both timed."""
    a, b = mine.get(what) or [], theirs.get(what) or []
    per = ([b[k] / a[k] for k in a if k in b] if isinstance(a, dict) else [y / x for x, y in zip(a, b)])
    return f"{min(per):.2f}–{max(per):.2f}" if per else "—"


def derivatives_section(R):
    from .derivatives import FUNCTIONS, PIN, TARGET, TARGETED, __doc__ as what
    G = R.get("derivatives")
    if not G:
        return []
    out = ["## Derivatives of the dynamics against Pinocchio (issue 11)", "",
           " ".join(what.split("\n\n")[1].split()) + " Each robot's derivatives-only build is generated fresh "
           "(casadi, default level); ns as in the speed table (same loop, same pools).", "",
           " ".join(what.split("\n\n")[2].split()), "",
           "Per round: Pinocchio / rdm of each round's medians over the layouts; per layout: of each layout's "
           "best round. Both show the spread the machine gives.", "",
           "| robot | n | function | ops casadi | ops sympy | derive s | rdm ns | Pinocchio | Pinocchio ns "
           "| Pinocchio / rdm | per round | per layout | target | met? |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    robots = [k for k in G if k != "measured_at"]
    for name in robots:
        g = G[name]
        for f in FUNCTIONS:
            mine, theirs = g["timing"][f"rdm:{f}"], g["timing"][f"pinocchio:{PIN[f]}"]
            r, pn = mine["ns"], theirs["ns"]
            target = name == "rediestro" and f in TARGETED
            out.append(f"| {name} | {g['dof']} | `{f}` | {_ops(g['ops'][f])} | {_ops(g['ops_sympy'][f])} | "
                       f"{g['derive_seconds'][f]:.2f} | {_ns(r)} | `{PIN[f]}` | {_ns(pn)} | **{pn / r:.2f}×** | "
                       f"{_spread(mine, theirs, 'rounds')} | {_spread(mine, theirs, 'layouts')} | "
                       + (f"≥ {TARGET:g}× | {_yes(pn / r >= TARGET)} |" if target else "— | — |"))
    worst = max(G[k]["check_pinocchio"] for k in robots)
    compile_s = ", ".join(f"{k} {G[k]['compile_seconds']:.2f} s" for k in robots)
    out += ["", "Checked before timing: every function against Pinocchio's at a random state, worst relative "
            f"error {worst:.1e}" + (f" (measured {G['measured_at']})" if G.get("measured_at") else "")
            + f". gcc on each derivatives-only module (the cffi build): {compile_s}.", ""]
    return out


def write(R: dict, out_dir: Path = BENCH) -> Path:
    out_dir = Path(out_dir)
    lines = ["# rdm benchmark report", "",
             "Written by `make bench` (`python -m bench.run`); every number below was measured in the run "
             "described under Machine. Reproduce with `make bench` (the Pinocchio comparison program compiles "
             "once, a few minutes, and is cached in `bench/build/`).", ""]
    for sec in (machine_section, ops_section, timing_section, levels_section, python_section, batch_section,
                context_section,
                pairs_section, avoidance_section, regressor_section, derivatives_section, sweep_section, scale_section, runtime_section):
        lines += sec(R)
    md = out_dir / "REPORT.md"
    md.write_text("\n".join(lines).rstrip() + "\n")
    plot(R, out_dir / "scale.png")
    return md


if __name__ == "__main__":
    write(json.loads((BUILD / "results.json").read_text()))
    sys.exit(0)
