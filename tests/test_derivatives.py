"""inverse_dynamics_derivatives, forward_dynamics_derivatives and tool_acceleration_derivatives
(rdm/derive/derivatives.py) against central differences of the compiled inverse_dynamics /
forward_dynamics / jacobian and jacobian_dot_qd and against Pinocchio's computeRNEADerivatives /
computeABADerivatives / getFrameAccelerationDerivatives, every robot with both back-ends."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from rdm import generate as gen
from rdm.loader import Robot
from rdm.model import parse
from conftest import random_states, rel_err, robot_path

H = 1e-5            # central differences: truncation ~ H^2 |f'''|, rounding ~ eps |f| / H
FD_TOL = 1e-6
PIN_TOL = 1e-10


def _central(f, x, h=H):
    return np.column_stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))])


def _states(robot, count=3):
    return random_states(robot.model, count, seed=11)


def test_inverse_dynamics_derivatives_are_the_differences_of_inverse_dynamics(robot):
    for q, qd, qdd, F in _states(robot):
        dq, dqd = robot.inverse_dynamics_derivatives(q, qd, qdd, F)
        assert rel_err(dq, _central(lambda x: robot.inverse_dynamics(x, qd, qdd, F), q)) < FD_TOL
        assert rel_err(dqd, _central(lambda x: robot.inverse_dynamics(q, x, qdd, F), qd)) < FD_TOL


def test_forward_dynamics_derivatives_are_the_differences_of_forward_dynamics(robot):
    for q, qd, qdd, F in _states(robot):
        tau = robot.inverse_dynamics(q, qd, qdd, F)
        dq, dqd, dtau = robot.forward_dynamics_derivatives(q, qd, tau, F)
        assert rel_err(dq, _central(lambda x: robot.forward_dynamics(x, qd, tau, F), q)) < FD_TOL
        assert rel_err(dqd, _central(lambda x: robot.forward_dynamics(q, x, tau, F), qd)) < FD_TOL
        assert rel_err(dtau, _central(lambda x: robot.forward_dynamics(q, qd, x, F), tau)) < FD_TOL
        # d qdd / d tau = M^-1 (the doc's claim), and the chain rule d qdd / d x = -M^-1 d tau / d x at qdd = FD
        assert rel_err(dtau @ robot.mass_matrix(q), np.eye(len(q))) < 1e-12
        id_q, id_qd = robot.inverse_dynamics_derivatives(q, qd, robot.forward_dynamics(q, qd, tau, F), F)
        assert rel_err(dq, -dtau @ id_q) < 1e-10 and rel_err(dqd, -dtau @ id_qd) < 1e-10


def test_stacked_states_give_each_row(casadi_robot):
    """A batch of states (the loader's stacked call) gives each state's derivatives."""
    states = _states(casadi_robot, 4)
    Q, QD, QDD, F = (np.array(x) for x in zip(*states))
    for got, want in zip(casadi_robot.forward_dynamics_derivatives(Q, QD, QDD, F),
                         zip(*(casadi_robot.forward_dynamics_derivatives(*s) for s in states))):
        assert np.array_equal(got, np.array(want))


def test_against_pinocchio_rnea_and_aba_derivatives(robot):
    """Pinocchio's derivatives take the external force fixed in the last joint's frame (fext, on the
    robot: -F moved from the tool point to the joint origin); rdm's F is fixed in world axes at the tool
    point, a point of the last body, so only the rotation changes its joint-axes coordinates: with w_k
    the joint frame's angular Jacobian column (its own axes) and r the tool point there, the force f
    and the moment n_t about the tool point change by -w_k x f and -w_k x n_t, and fext by
    (-w_k x f, -w_k x n_t + r x (-w_k x f)), entering tau through -J^T fext and qdd through M^-1 J^T fext
    (J the joint's body Jacobian)."""
    pin = pytest.importorskip("pinocchio")
    import reference as ref
    m = robot.model
    pm = ref.pinocchio_model(m)
    pd = pm.createData()
    tool = pm.getFrameId("tool")
    j = pm.frames[tool].parentJoint
    r = pm.frames[tool].placement.translation
    for q, qd, qdd, F in _states(robot):
        pin.forwardKinematics(pm, pd, q)
        R = pd.oMi[j].rotation
        f, n_t = R.T @ -F[:3], R.T @ -F[3:]
        fext = pin.StdVec_Force()
        for k in range(pm.njoints):
            fext.append(pin.Force(f, n_t + np.cross(r, f)) if k == j else pin.Force.Zero())
        J = pin.computeJointJacobian(pm, pd, q, j)
        df = [-np.cross(w, f) for w in J[3:].T]
        dfext = np.column_stack([np.r_[d, -np.cross(w, n_t) + np.cross(r, d)] for w, d in zip(J[3:].T, df)])

        tau_p = pin.rnea(pm, pd, q, qd, qdd, fext).copy()
        assert rel_err(robot.inverse_dynamics(q, qd, qdd, F), tau_p) < PIN_TOL      # the force mapping itself
        dq_p, dv_p, _ = (x.copy() for x in pin.computeRNEADerivatives(pm, pd, q, qd, qdd, fext))
        dq, dqd = robot.inverse_dynamics_derivatives(q, qd, qdd, F)
        assert rel_err(dq, dq_p - J.T @ dfext) < PIN_TOL
        assert rel_err(dqd, dv_p) < PIN_TOL

        tau = tau_p + np.random.default_rng(3).normal(0.0, 1.0, m.dof)
        dq_p, dv_p, Minv = (x.copy() for x in pin.computeABADerivatives(pm, pd, q, qd, tau, fext))
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        dq, dqd, dtau = robot.forward_dynamics_derivatives(q, qd, tau, F)
        assert rel_err(dq, dq_p + Minv @ J.T @ dfext) < PIN_TOL
        assert rel_err(dqd, dv_p) < PIN_TOL
        assert rel_err(dtau, Minv) < PIN_TOL


def test_tool_acceleration_derivatives_are_the_differences_of_the_tool_acceleration(robot):
    """xdd = J qdd + J-dot q-dot of the compiled jacobian and jacobian_dot_qd, differenced."""
    for q, qd, qdd, _ in _states(robot):
        def xdd(q, qd):
            return robot.jacobian(q) @ qdd + robot.jacobian_dot_qd(q, qd)
        dq, dqd = robot.tool_acceleration_derivatives(q, qd, qdd)
        assert dq.shape == dqd.shape == (6, robot.n)
        assert rel_err(dq, _central(lambda x: xdd(x, qd), q)) < FD_TOL
        assert rel_err(dqd, _central(lambda x: xdd(q, x), qd)) < FD_TOL
        _, dqd0 = robot.tool_acceleration_derivatives(q, qd, np.zeros(robot.n))
        assert rel_err(dqd0, _central(lambda x: robot.jacobian_dot_qd(q, x), qd)) < FD_TOL


def test_tool_acceleration_derivatives_against_pinocchio(robot):
    """Pinocchio's getFrameAccelerationDerivatives / getFrameVelocityDerivatives in the tool frame
    (LOCAL), turned into the classical acceleration in world axes (bench.pinocchio_cpp.classical_world)."""
    pin = pytest.importorskip("pinocchio")
    import reference as ref
    from bench.pinocchio_cpp import classical_world
    pm = ref.pinocchio_model(robot.model)
    pd = pm.createData()
    tool, LOCAL = pm.getFrameId("tool"), pin.ReferenceFrame.LOCAL
    for q, qd, qdd, _ in _states(robot):
        pin.computeForwardKinematicsDerivatives(pm, pd, q, qd, qdd)
        v_dq, a_dq, a_dv, J = (x.copy() for x in pin.getFrameAccelerationDerivatives(pm, pd, tool, LOCAL))
        R = pin.updateFramePlacement(pm, pd, tool).rotation
        v, a = (x.vector for x in (pin.getFrameVelocity(pm, pd, tool, LOCAL), pin.getFrameAcceleration(pm, pd, tool, LOCAL)))
        dq_p, dqd_p = classical_world(R, v, a, v_dq, a_dq, a_dv, J)
        dq, dqd = robot.tool_acceleration_derivatives(q, qd, qdd)
        assert rel_err(dq, dq_p) < PIN_TOL and rel_err(dqd, dqd_p) < PIN_TOL


FUNCTIONS = ["inverse_dynamics", "forward_dynamics", "inverse_dynamics_derivatives", "forward_dynamics_derivatives"]


def test_mounted_robot_derivatives_hold_the_wrench_in_world_axes(tmp_path):
    """On a robot mounted upside down and turned (base rotation, gravity in world axes), the wrench is
    in world axes: the derivatives are still the differences of the dynamics (F held fixed)."""
    data = yaml.safe_load(robot_path("planar3").read_text())
    data["base"] = {"position": [0.1, -0.2, 1.5], "rpy": [3.0, 0.4, -0.7]}
    model = parse(data, "mounted.yaml")
    robot = Robot(model, gen.generate(model, out=tmp_path, quiet=True, functions=FUNCTIONS))
    for q, qd, qdd, F in random_states(model, 3, seed=2):
        dq, dqd = robot.inverse_dynamics_derivatives(q, qd, qdd, F)
        assert rel_err(dq, _central(lambda x: robot.inverse_dynamics(x, qd, qdd, F), q)) < FD_TOL
        tau = robot.inverse_dynamics(q, qd, qdd, F)
        dq, dqd, dtau = robot.forward_dynamics_derivatives(q, qd, tau, F)
        assert rel_err(dq, _central(lambda x: robot.forward_dynamics(x, qd, tau, F), q)) < FD_TOL


def test_singular_mass_matrix_refuses_forward_dynamics_derivatives(tmp_path):
    """Where M(q) is singular both functions that solve with M are refused with the same reason;
    inverse_dynamics_derivatives (no solve) is still generated."""
    data = yaml.safe_load(robot_path("planar3").read_text())
    data["links"][2].update(mass=0, com=[0, 0, 0], inertia={k: 0 for k in ("xx", "yy", "zz", "xy", "yz", "zx")})
    model = parse(data, "massless.yaml")
    m = gen.read_manifest(gen.generate(model, out=tmp_path, quiet=True, functions=FUNCTIONS))
    assert list(m["functions"]) == ["inverse_dynamics", "inverse_dynamics_derivatives"]
    reason = "M(q) is singular (link3: joint 3 moves no mass, inertia or rotor inertia)"
    assert m["refused"] == {"forward_dynamics": reason, "forward_dynamics_derivatives": reason}


def test_bench_report_section_rates_rediestro_against_the_target():
    """bench/derivatives.py's REPORT.md rows: the ratio Pinocchio / rdm, rated against the target on
    REDIESTRO only."""
    from bench import derivatives as bd, report
    ops = {"total": 10, "add": 5, "mul": 5, "calls": {}}
    g = {"dof": 7, "ops": dict.fromkeys(bd.FUNCTIONS, ops), "ops_sympy": dict.fromkeys(bd.FUNCTIONS, ops),
         "derive_seconds": dict.fromkeys(bd.FUNCTIONS, 0.5), "compile_seconds": 1.0, "check_pinocchio": 1e-15,
         "timing": {"rdm:inverse_dynamics_derivatives": {"ns": 100.0}, "rdm:forward_dynamics_derivatives": {"ns": 200.0},
                    "rdm:tool_acceleration_derivatives": {"ns": 100.0},
                    "pinocchio:computeRNEADerivatives": {"ns": 400.0}, "pinocchio:computeABADerivatives": {"ns": 500.0},
                    "pinocchio:frameAccelerationDerivatives": {"ns": 150.0}}}
    rows = [r for r in report.derivatives_section({"derivatives": {"rediestro": g, "planar3": g}}) if r.startswith("| ")]
    assert rows[1].endswith("| **4.00×** | — | — | ≥ 3× | yes |") and rows[2].endswith("| **2.50×** | — | — | ≥ 3× | **no** |")
    assert rows[3].endswith("| **1.50×** | — | — | — | — |") and rows[4].endswith("| **4.00×** | — | — | — | — |")
    g["timing"] = {**g["timing"], "rdm:inverse_dynamics_derivatives": {"ns": 100.0, "rounds": [100.0, 120.0],
                                                                        "layouts": {"0": 100.0, "8": 150.0}},
                   "pinocchio:computeRNEADerivatives": {"ns": 400.0, "rounds": [400.0, 300.0],
                                                        "layouts": {"0": 420.0, "8": 300.0}}}
    rows = [r for r in report.derivatives_section({"derivatives": {"rediestro": g}}) if r.startswith("| ")]
    assert rows[1].endswith("| **4.00×** | 2.50–4.00 | 2.00–4.20 | ≥ 3× | yes |")


def test_timings_over_layouts_take_the_median_of_each_layouts_best_round():
    from bench.derivatives import over_layouts
    key = ("rdm", "inverse_dynamics_derivatives")
    per = {0: {key: {"ns": 100.0, "min": 90.0, "rounds": [100.0, 130.0]}},
           8: {key: {"ns": 150.0, "min": 140.0, "rounds": [160.0, 150.0]}},
           16: {key: {"ns": 120.0, "min": 95.0, "rounds": [120.0, 125.0]}}}
    t = over_layouts(per)["rdm:inverse_dynamics_derivatives"]
    assert t == {"ns": 120.0, "min": 90.0, "layouts": {0: 100.0, 8: 150.0, 16: 120.0}, "rounds": [120.0, 130.0]}
