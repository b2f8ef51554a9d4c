"""Pinocchio's C++ algorithms, header-only from the `pin` wheel (+ cmeel-eigen, cmeel-boost): compile
bench/pinocchio_bench.cpp once with the harness' flags and cache the object under bench/build/ by a
hash of its source, timing.h, the flags, the compiler and the Pinocchio version; the program is linked
from it in each layout asked for (common.LAYOUTS)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import BENCH, BUILD, CXX, OPT, CachedBuild, compiler_version, digest, layout_exe, link, run, site_include

SRC = BENCH / "pinocchio_bench.cpp"
# Pinocchio's CMake interface definitions for header-only use (lib/cmake/pinocchio/pinocchioTargets.cmake)
DEFINES = ["-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
           "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12"]
EXTRA = ["-std=c++17", "-DNDEBUG", "-w"]     # NDEBUG: Eigen's release mode (no asserts)
NAMES = {  # rdm function -> (Pinocchio timing name, what it runs)
    "inverse_dynamics": ("rnea", "rnea(q, v, a)"),
    "mass_matrix": ("crba", "crba(q) (upper triangle)"),
    "bias_forces": ("nonLinearEffects", "nonLinearEffects(q, v)"),
    "gravity": ("computeGeneralizedGravity", "computeGeneralizedGravity(q)"),
    "pose_jacobian_jdot": ("fk_acc_jacobians", "forwardKinematics(q, v, 0) + updateFramePlacement + "
                           "getFrameClassicalAcceleration + computeJointJacobians + getFrameJacobian"),
    "forward_dynamics": ("aba", "aba(q, v, tau)"),
    "jacobian": ("computeFrameJacobian", "computeFrameJacobian(q, tool, LOCAL_WORLD_ALIGNED)"),
    "forward_kinematics": ("fk_frame", "forwardKinematics(q) + updateFramePlacement(tool)"),
    "coriolis_matrix": ("computeCoriolisMatrix", "computeCoriolisMatrix(q, v)"),
    "regressor": ("computeJointTorqueRegressor", "computeJointTorqueRegressor(q, v, a): n x 10n over the "
                  "standard parameters, the RNEA's C (qd_r = qd), no armature"),
    "inverse_dynamics_derivatives": ("computeRNEADerivatives", "computeRNEADerivatives(q, v, a): dtau/dq, "
                                     "dtau/dv (and M)"),
    "forward_dynamics_derivatives": ("computeABADerivatives", "computeABADerivatives(q, v, tau): dqdd/dq, "
                                     "dqdd/dv, M^-1 (upper triangle)"),
    "tool_acceleration_derivatives": ("frameAccelerationDerivatives", "computeForwardKinematicsDerivatives(q, v, a) "
                                      "+ getFrameAccelerationDerivatives(tool, LOCAL): the tool's spatial "
                                      "acceleration's derivatives in its own frame (`classical_world` on top, "
                                      "not timed, gives rdm's classical acceleration in world axes)"),
}


def classical_world(R, v, a, v_dq, a_dq, a_dv, J):
    """(d xdd / d q, d xdd / d qd) of rdm's tool_acceleration_derivatives from Pinocchio's LOCAL frame
    quantities (spatial velocity v and acceleration a as [linear; angular], their derivatives, the frame
    Jacobian J, the rotation R): the classical acceleration there is c = a + w x v, xdd = R c, and the
    q-partials of R c add R [w_k]x c, w_k the angular Jacobian column (the frame's own axes)."""
    def skew(x):
        return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])
    lin, ang = v[:3], v[3:]
    c = np.r_[a[:3] + np.cross(ang, lin), a[3:]]

    def d_classical(da, dv):          # d (a + w x v) = da + dw x v + w x dv, linear rows
        return np.r_[da[:3] - skew(lin) @ dv[3:] + skew(ang) @ dv[:3], da[3:]]
    turn = np.r_[np.cross(J[3:].T, c[:3]).T, np.cross(J[3:].T, c[3:]).T]
    dq, dqd = d_classical(a_dq, v_dq) + turn, d_classical(a_dv, J)
    return tuple(np.r_[R @ d[:3], R @ d[3:]] for d in (dq, dqd))


def pin_version() -> str:
    try:
        import pinocchio
        return pinocchio.__version__
    except ImportError:
        return "unknown"


def command(obj: Path) -> list:
    inc = site_include()
    return [CXX, *OPT, *EXTRA, *DEFINES, f"-I{inc}", f"-I{inc / 'eigen3'}", f"-I{BENCH}", "-c", str(SRC),
            "-o", str(obj)]


def object_path() -> Path:
    key = digest(SRC.read_bytes(), (BENCH / "timing.h").read_bytes(), " ".join(OPT + EXTRA + DEFINES),
                 compiler_version(CXX), pin_version())
    return BUILD / "pinocchio" / f"pinocchio_bench-{key}.o"


class Build(CachedBuild):
    """The cached Pinocchio object, or a background compile of it (start() then wait()); wait() returns
    the program in layout 0, `layouts` the program in each layout."""

    def __init__(self):
        super().__init__(object_path(), command, "Pinocchio comparison")

    def wait(self, timeout=1800) -> Path:
        return self.layouts((0,), timeout)[0]

    def layouts(self, pads, timeout=1800) -> dict:
        """{pad: the program linked in that layout}, linked once and cached beside the object."""
        obj = super().wait(timeout)
        exe = obj.with_suffix("")
        programs = {pad: layout_exe(exe, pad) for pad in pads}
        for pad, program in programs.items():
            if not program.is_file():
                link([obj], exe, pad, cxx=True)
        return programs


def check(exe: Path, model, model_file: Path, robot, seed: int = 5) -> dict:
    """Run the C++ program's `check` mode at a random state and compare with rdm's kernels (wrench 0).
    Returns {what: relative error}; a wrong model would show here, not as a fast time."""
    rng = np.random.default_rng(seed)
    n = model.dof
    q = rng.uniform(-1.5, 1.5, n)
    for i, l in enumerate(model.links):
        if not l.revolute:
            q[i] = rng.uniform(0.1, 0.4)
    qd, qdd, tau = rng.uniform(-1, 1, n), rng.uniform(-2, 2, n), rng.uniform(-10, 10, n)
    state = model_file.with_suffix(".state")
    state.write_text("\n".join(" ".join(repr(float(x)) for x in v) for v in (q, qd, qdd, tau)) + "\n")
    out = {}
    for line in run([exe, model_file, "check", state]).stdout.splitlines():
        k, *vals = line.split()
        out[k] = np.array([float(v) for v in vals])
    p, R, J, a = robot.pose_jacobian_jdot(q, qd)
    pairs = {
        "rnea vs inverse_dynamics": (out["rnea"], robot.inverse_dynamics(q, qd, qdd)),
        "crba vs mass_matrix": (out["crba"], robot.mass_matrix(q).ravel()),
        "nonLinearEffects vs bias_forces": (out["nle"], robot.bias_forces(q, qd)),
        "computeGeneralizedGravity vs gravity": (out["gravity"], robot.gravity(q)),
        "aba vs forward_dynamics": (out["aba"], robot.forward_dynamics(q, qd, tau)),
        "computeCoriolisMatrix vs coriolis_matrix": (out["coriolis_matrix"], robot.coriolis_matrix(q, qd).ravel()),
        "computeFrameJacobian vs jacobian": (out["jacobian"], robot.jacobian(q).ravel()),
        "frame placement vs pose": (np.r_[out["p"], out["R"]], np.r_[p, R.ravel()]),
        "classical acceleration vs J-dot q-dot": (out["jdot_qd"], a),
        "computeJointTorqueRegressor x parameters + armature qdd vs inverse_dynamics":
            (out["regressor"].reshape(n, -1) @ out["dynamic_parameters"] + out["armature"] * qdd,
             robot.inverse_dynamics(q, qd, qdd)),
    }
    if "inverse_dynamics_derivatives" in getattr(robot, "manifest", {}).get("functions", {}):
        dq, dv = robot.inverse_dynamics_derivatives(q, qd, qdd)
        pairs["computeRNEADerivatives vs inverse_dynamics_derivatives"] = (np.r_[out["dtau_dq"], out["dtau_dv"]],
                                                                           np.r_[dq.ravel(), dv.ravel()])
        dq, dv, dt = robot.forward_dynamics_derivatives(q, qd, tau)
        pairs["computeABADerivatives vs forward_dynamics_derivatives"] = (
            np.r_[out["ddq_dq"], out["ddq_dv"], out["Minv"]], np.r_[dq.ravel(), dv.ravel(), dt.ravel()])
    if "tool_acceleration_derivatives" in getattr(robot, "manifest", {}).get("functions", {}):
        want = classical_world(out["fa_R"].reshape(3, 3), out["fa_v"], out["fa_a"],
                               *(out[f"fa_{k}"].reshape(6, n) for k in ("v_dq", "a_dq", "a_dv", "J")))
        got = robot.tool_acceleration_derivatives(q, qd, qdd)
        pairs["frameAccelerationDerivatives vs tool_acceleration_derivatives"] = (
            np.concatenate([x.ravel() for x in want]), np.concatenate([x.ravel() for x in got]))
    return {k: float(np.max(np.abs(x - y)) / max(1.0, float(np.max(np.abs(y))))) for k, (x, y) in pairs.items()}


def time_all(exe: Path, model_file: Path, pooldir: Path, repeats: int, target_us: float, only=None) -> dict:
    from .harness import parse
    cmd = [exe, model_file, "time", pooldir, repeats, target_us] + ([only] if only else [])
    return parse(run(cmd, timeout=600).stdout)


class NumericRobot:
    """rdm's derivations evaluated in plain floats (the 'numeric' back-end): the reference for the
    Pinocchio model of a synthetic chain, whose kernels are not compiled into an extension."""
    manifest: dict = {}          # no build: `check` compares the kernels every robot has

    def __init__(self, model):
        from rdm.derive.chain import chain
        self.ch = chain(model)
        self.n = model.dof

    def _call(self, name, *args):
        from rdm.derive.functions import BY_NAME, derive
        from rdm.symbolic.numeric import NumericBackend
        spec = BY_NAME[name]
        ins = spec.inputs(self.n)
        vals = [list(map(float, a)) for a in args] + [[0.0] * p.size for p in ins[len(args):]]
        out = derive(spec, self.ch, NumericBackend(vals))
        p = len(spec.parameters(self.ch).names) if spec.per_parameter else None
        res = tuple(np.array(out[port.name]) for port in spec.out_ports(self.n, p))
        return res[0] if len(res) == 1 else res

    def __getattr__(self, name):
        return lambda *args: self._call(name, *args)
