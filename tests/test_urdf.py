"""URDF in and out (rdm/urdf.py, issue 11).

In: five published arms (robots/*.urdf, from example-robot-data) imported base -> tip and generated,
against Pinocchio's own URDF parser on the same file, reduced with every joint off the chain locked at
0 (pinocchio.buildReducedModel): tip pose, Jacobian, M, inverse dynamics with a tool wrench, gravity,
forward dynamics. Out: `rdm export` of REDIESTRO, planar3, stanford and an imported arm loaded by
Pinocchio's parser: the same dynamics, M - diag(rotor inertia) (URDF has no armature). Bad URDFs: one
line, exit 2, nothing written."""
from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import rdm
from conftest import rel_err, robot_path
from rdm import urdf
from rdm.errors import RdmInputError
from rdm.model import load_model
from test_model_mounting import MOUNTS, mounted

pin = pytest.importorskip("pinocchio")

ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-9
# arm: (file, tip link, what it exercises)
ARMS = {
    "panda": ("panda.urdf", "panda_hand_tcp", "7-DOF; gripper branch with a mimic finger merged"),
    "xarm7": ("xarm7.urdf", "link_eef", "7-DOF; a fixed world joint at the root"),
    "ur5": ("ur5.urdf", "tool0", "6-DOF; three parallel axes"),
    "kinova_j2s6s200": ("kinova_j2s6s200.urdf", "j2s6s200_end_effector", "6-DOF; continuous joints, fingers"),
    "z1": ("z1.urdf", "gripperStator", "6-DOF; a revolute gripper joint off the chain"),
}


def pin_reduced(path, keep):
    """Pinocchio's model of the URDF with every joint not named in `keep` locked at 0."""
    full = pin.buildModelFromUrdf(str(path))
    lock = [i for i in range(1, full.njoints) if full.names[i] not in keep]
    return pin.buildReducedModel(full, lock, pin.neutral(full))


def pin_q(pm, q):
    """rdm's joint angles as Pinocchio's configuration (a continuous joint is (cos, sin))."""
    out = []
    for j in pm.joints[1:]:
        qi = q[j.idx_v]
        out += [qi] if j.nq == 1 else [np.cos(qi), np.sin(qi)]
    return np.array(out)


def compare(robot, pm, frame, armature=None, seed=0, record=None):
    """rdm's kernels against Pinocchio at random states; `armature` is subtracted from rdm's M and ID
    (a URDF model has none). Returns {quantity: max relative error}."""
    n = robot.model.dof
    assert pm.nv == n
    pd = pm.createData()
    arm = np.zeros(n) if armature is None else np.asarray(armature)
    rng = np.random.default_rng(seed)
    worst = {}
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2.5, 2.5, n), rng.normal(0, 1, n), rng.normal(0, 2, n)
        F = np.concatenate([rng.normal(0, 20, 3), rng.normal(0, 2, 3)])
        qp = pin_q(pm, q)
        pin.computeJointJacobians(pm, pd, qp)
        pin.updateFramePlacements(pm, pd)
        X = pd.oMf[frame]
        J = pin.getFrameJacobian(pm, pd, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        M = pin.crba(pm, pd, qp)
        M = np.triu(M) + np.triu(M, 1).T
        G = pin.computeGeneralizedGravity(pm, pd, qp).copy()
        tau = pin.rnea(pm, pd, qp, qd, qdd).copy() + J.T @ F
        u = rng.normal(0, 1 + np.abs(G))
        p, R = robot.forward_kinematics(q)
        for what, got, want in (
                ("tip position", p, X.translation), ("tip rotation", R, X.rotation), ("Jacobian", robot.jacobian(q), J),
                ("M", robot.mass_matrix(q) - np.diag(arm), M), ("gravity", robot.gravity(q), G),
                ("inverse dynamics", robot.inverse_dynamics(q, qd, qdd, F) - arm * qdd, tau),
                ("forward dynamics", robot.forward_dynamics(q, qd, u, F),
                 np.linalg.solve(M + np.diag(arm), u - (pin.nonLinearEffects(pm, pd, qp, qd) + J.T @ F)))):
            e = rel_err(got, want)
            worst[what] = max(worst.get(what, 0.0), e)
            assert e < TOL, f"{robot.model.name}: {what} differs from Pinocchio by {e:.2e}"
    return worst


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("urdf")


@pytest.mark.parametrize("arm", sorted(ARMS))
def test_published_arm_against_pinocchio(arm, out):
    file, tip, _ = ARMS[arm]
    path = ROOT / "robots" / file
    u = urdf.read(path)
    m = urdf.model(path, tip)
    chain = urdf.chain(u, tip)[2]
    robot = rdm.load(m, out=out)
    pm = pin_reduced(path, {j.name for j in chain})
    compare(robot, pm, pm.getFrameId(tip, pin.FrameType.BODY))
    # limits and friction carried over
    for link, j in zip(m.links, chain):
        if j.type == "continuous":
            assert link.lower == -np.inf and link.upper == np.inf
        else:
            assert (link.lower, link.upper) == (j.lower, j.upper)
        assert link.velocity == (j.velocity or np.inf) and link.effort == (j.effort or np.inf)
        assert (link.motor.viscous, link.motor.coulomb) == (j.damping, j.friction)


def test_import_writes_the_same_model(out):
    """`rdm import` writes a YAML that reads back to the model generated from the URDF directly."""
    path = ROOT / "robots" / "panda.urdf"
    yaml_path = out / "panda.yaml"
    r = subprocess.run([sys.executable, "-m", "rdm", "import", str(path), "--tip", "panda_hand_tcp", "--out",
                        str(yaml_path)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert yaml_path.read_text().startswith("# imported by `rdm import` from panda.urdf")
    assert load_model(yaml_path).digest == urdf.model(path, "panda_hand_tcp").digest


def test_dh_form_of_the_ur5(out):
    """The UR5's published modified-DH lengths come out (a2 = 0.425, a3 = 0.39225, d4 = 0.10915,
    d5 = 0.09465), the shoulder offset goes into the mounting (0.089159), the parallel axes 2-4 get
    d = 0 where the free offset allows, and no twist other than 0 or +-90 deg appears."""
    m = urdf.model(ROOT / "robots" / "ur5.urdf", "tool0")
    assert [round(l.a, 6) for l in m.links] == [0, 0, 0.425, 0.39225, 0, 0]
    assert [round(l.d, 6) for l in m.links] == [0, 0, 0, 0.10915, 0.09465, 0]
    assert all(round(abs(l.alpha), 9) in (0, round(np.pi / 2, 9)) for l in m.links)
    assert m.base_position[2] == pytest.approx(0.089159)


def test_base_link_other_than_the_root():
    """--base panda_link2: the chain of joints 3..7, its world the frame of panda_link2; its tool pose
    is Pinocchio's oMf(link2)^-1 oMf(tip) of the whole arm for any q1, q2."""
    path = ROOT / "robots" / "panda.urdf"
    m = urdf.model(path, "panda_hand_tcp", base="panda_link2")
    assert m.dof == 5
    full = pin.buildModelFromUrdf(str(path))
    pd = full.createData()
    rng = np.random.default_rng(3)
    from reference import homogeneous, fk
    for _ in range(3):
        q = pin.neutral(full)
        q[:7] = rng.uniform(-1.5, 1.5, 7)
        pin.framesForwardKinematics(full, pd, q)
        want = pd.oMf[full.getFrameId("panda_link2")].inverse() * pd.oMf[full.getFrameId("panda_hand_tcp")]
        p, R = fk(m, q[2:7])      # the numpy DH reference, in frame {0}
        got = homogeneous(m.base_rotation, m.base_position) @ homogeneous(R, p)
        assert np.allclose(got, want.homogeneous, atol=1e-12)


def test_limits_friction_and_parallel_offsets(tmp_path):
    """A synthetic 3-joint URDF: <limit> and <dynamics> carried over, a revolute joint with
    lower = upper = 0 has no limits, the prismatic joint's limits in m, parallel axes 1-2 with the
    second joint raised 0.2 along them: the free offset puts x_1 through O_2 (d_2 = 0); and the
    dynamics against Pinocchio."""
    f = tmp_path / "three.urdf"
    f.write_text(textwrap.dedent("""\
        <robot name="Three-Joint arm">
          <link name="base"/>
          <link name="l1"><inertial><mass value="2"/><origin xyz="0.1 0 0"/>
            <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
          <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
          <link name="l3"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
            <limit lower="-2" upper="2.5" effort="40" velocity="3"/><dynamics damping="0.5" friction="1.5"/></joint>
          <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0.2"/>
            <axis xyz="0 0 1"/><limit lower="0" upper="0" effort="0" velocity="0"/></joint>
          <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/>
            <axis xyz="1 0 0"/><limit lower="-0.1" upper="0.25" effort="100" velocity="0.5"/></joint>
        </robot>"""))
    m = urdf.model(f, "l3")
    l1, l2, l3 = m.links
    assert m.name == "three_joint_arm" and [l.joint for l in m.links] == ["revolute", "revolute", "prismatic"]
    assert (l1.lower, l1.upper, l1.velocity, l1.effort) == (-2, 2.5, 3, 40)
    assert (l1.motor.viscous, l1.motor.coulomb) == (0.5, 1.5)
    assert (l2.lower, l2.upper, l2.velocity, l2.effort) == (-np.inf, np.inf, np.inf, np.inf)
    assert (l3.lower, l3.upper) == (-0.1, 0.25)
    assert l2.a == pytest.approx(0.4) and l2.d == 0 and m.base_position[2] == pytest.approx(0.2)
    assert l1.com == pytest.approx((0.1, 0, -0.2))      # frame {1} raised to O_2's height
    robot = rdm.load(m, out=tmp_path)
    pm = pin_reduced(f, {"j1", "j2", "j3"})
    compare(robot, pm, pm.getFrameId("l3", pin.FrameType.BODY))


BAD = {   # name: (URDF text or None for a shipped file, tip, field named in the error)
    "malformed": ('<robot name="x"><link name="a"></robot>', "a", "xml"),
    "not a robot": ('<model name="x"/>', "a", "robot"),
    "unknown tip": (None, "panda_link99", "tip"),
    "loop": ("""<robot name="x"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c"/></joint>
        <joint name="j3" type="revolute"><parent link="a"/><child link="c"/></joint></robot>""", "c", "joint[j3]"),
    "mimic on the chain": ("""<robot name="x"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><mimic joint="j1"/></joint></robot>""",
                           "c", "joint[j2]"),
    "floating": ("""<robot name="x"><link name="world"/><link name="b"/><link name="c"/>
        <joint name="free" type="floating"><parent link="world"/><child link="b"/></joint>
        <joint name="j1" type="revolute"><parent link="b"/><child link="c"/></joint></robot>""", "c", "joint[free]"),
    "unphysical inertia": ("""<robot name="x"><link name="a"/><link name="b"><inertial><mass value="1"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint></robot>""", "b", "link[b].inertia"),
    "nearly parallel axes": ("""<robot name="x"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0.1"/>
        <axis xyz="1e-6 0 1"/></joint></robot>""", "c", "joint[j2]"),
    "bad number": ("""<robot name="x"><link name="a"/><link name="b"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 nan"/></joint></robot>""",
                   "b", "joint[j1].origin.xyz"),
    "billion laughs": ("""<?xml version="1.0"?>
        <!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
        <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">]>
        <robot name="&lol2;"><link name="a"/></robot>""", "a", "xml"),
    "external DTD": ("""<?xml version="1.0"?>
        <!DOCTYPE robot SYSTEM "file:///etc/passwd"><robot name="x"><link name="a"/></robot>""", "a", "xml"),
    "external entity": ("""<?xml version="1.0"?>
        <!DOCTYPE r [<!ENTITY e SYSTEM "file:///etc/passwd">]><robot name="&e;"/>""", "a", "xml"),
    "undefined entity": ('<robot name="&e;"><link name="a"/></robot>', "a", "xml"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf(case, tmp_path):
    text, tip, field = BAD[case]
    path = ROOT / "robots" / "panda.urdf" if text is None else tmp_path / "bad.urdf"
    if text is not None:
        path.write_text(text)
    with pytest.raises(RdmInputError) as e:
        urdf.model(path, tip)
    assert e.value.field == field, str(e.value)
    target = tmp_path / "out.yaml"
    r = subprocess.run([sys.executable, "-m", "rdm", "import", str(path), "--tip", tip, "--out", str(target)],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and f": {field}: " in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not target.exists() and not list(tmp_path.glob(".out.yaml*"))


def test_cli_urdf_options(tmp_path):
    """rdm check/generate take a URDF with --tip; without it, or --tip on a YAML: one line, exit 2."""
    def run(*args):
        return subprocess.run([sys.executable, "-m", "rdm", *args], capture_output=True, text=True, cwd=ROOT)
    r = run("check", "robots/ur5.urdf", "--tip", "tool0")
    assert r.returncode == 0 and "dof          6 (RRRRRR)" in r.stdout and "base         p = [0.0, 0.0, 0.089159]" in r.stdout
    r = run("generate", "robots/ur5.urdf", "--tip", "tool0", "--out", str(tmp_path), "--quiet")
    assert r.returncode == 0 and r.stdout.startswith("rdm: ur5: "), r.stderr
    assert (tmp_path / "ur5" / "manifest.json").is_file()
    for args, field in ((("check", "robots/ur5.urdf"), "tip"), (("check", "planar3", "--tip", "x"), "tip")):
        r = run(*args)
        assert r.returncode == 2 and f": {field}: " in r.stderr and r.stderr.count("\n") == 1, r.stderr


# ----------------------------------------------------------------------------------- out
@pytest.mark.parametrize("name", ["rediestro", "planar3", "stanford", "rediestro_ceiling"])
def test_export_against_pinocchio(name, tmp_path, tmp_path_factory):
    """`rdm export`: Pinocchio's parser on the URDF gives rdm's dynamics less the rotor inertia, which
    the URDF states in a comment per joint. The ceiling-mounted REDIESTRO (tests/test_model_mounting.py)
    checks the mounting against a fixed joint at the root of a URDF read by Pinocchio."""
    target = tmp_path / f"{name}.urdf"
    if name in MOUNTS:
        model = mounted(name)
        robot = rdm.load(model, out=tmp_path_factory.getbasetemp() / "mounted")   # test_model_mounting's build
        urdf.write_urdf(model, target)
    else:
        r = subprocess.run([sys.executable, "-m", "rdm", "export", name, "--urdf", str(target)],
                           capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr
        robot = rdm.load(robot_path(name))
    arm = [l.motor.rotor_inertia for l in robot.model.links]
    text = target.read_text()
    assert all(f"rotor inertia (armature) {a!r} kg m^2" in text for a in arm if a)
    pm = pin.buildModelFromUrdf(str(target))
    assert "Gravity (not a URDF quantity): " + " ".join(map(repr, robot.model.gravity)) in text
    pm.gravity = pin.Motion(np.array(robot.model.gravity), np.zeros(3))
    compare(robot, pm, pm.getFrameId("tool", pin.FrameType.BODY), armature=arm)


def test_round_trip_urdf_yaml_urdf(out):
    """An imported arm exported again: Pinocchio on the exported URDF equals Pinocchio on the original
    (reduced), and both equal rdm."""
    path = ROOT / "robots" / "kinova_j2s6s200.urdf"
    tip = "j2s6s200_end_effector"
    m = urdf.model(path, tip)
    again = out / "kinova_again.urdf"
    urdf.write_urdf(m, again)
    robot = rdm.load(m, out=out)
    pm = pin.buildModelFromUrdf(str(again))
    compare(robot, pm, pm.getFrameId("tool", pin.FrameType.BODY), seed=4)
    u = urdf.read(path)
    orig = pin_reduced(path, {j.name for j in urdf.chain(u, tip)[2]})
    rng = np.random.default_rng(8)
    d1, d2 = pm.createData(), orig.createData()
    for _ in range(3):
        q, qd, qdd = rng.uniform(-2, 2, m.dof), rng.normal(size=m.dof), rng.normal(size=m.dof)
        assert rel_err(pin.rnea(pm, d1, pin_q(pm, q), qd, qdd), pin.rnea(orig, d2, pin_q(orig, q), qd, qdd)) < TOL
        assert rel_err(pin.crba(pm, d1, pin_q(pm, q)), pin.crba(orig, d2, pin_q(orig, q))) < TOL



def test_cli_regressor_friction(tmp_path):
    """`rdm generate --regressor-friction` (rdm/cli.py): the build's regressor has the 2n friction
    columns FV<j>, FC<j> at the end (helper A's generate option), on a URDF's chain too."""
    import json
    r = subprocess.run([sys.executable, "-m", "rdm", "generate", "robots/ur5.urdf", "--tip", "tool0", "--quiet",
                        "--regressor-friction", "--out", str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    theta = json.loads((tmp_path / "ur5" / "manifest.json").read_text())["base_parameters"]
    assert theta["friction"] and theta["names"][-12:] == [f"FV{j}" for j in range(1, 7)] + [f"FC{j}" for j in range(1, 7)]


def test_unwritable_out(tmp_path):
    """An --out in a missing folder: one line naming the option, exit 2, nothing written."""
    for args, field in ((("import", "robots/ur5.urdf", "--tip", "tool0", "--out"), "out"), (("export", "planar3", "--urdf"), "urdf")):
        target = tmp_path / "missing" / "x"
        r = subprocess.run([sys.executable, "-m", "rdm", *args, str(target)], capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 2 and f": {field}: cannot write" in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert not (tmp_path / "missing").exists()


def _direction(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _xyz(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def _random_urdf(rng, n):
    """A random serial URDF of n moving joints: each axis random, parallel to the previous one, on the
    previous one's line, or crossing it; revolute, continuous or prismatic; a fixed link before each
    joint and a massive side branch (a fixed and a revolute joint off the chain)."""
    def rotation():
        R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        return R * np.sign(np.linalg.det(R))

    def origin(R, p):
        return f'<origin xyz="{_xyz(p)}" rpy="{_xyz(rdm.model.rpy_angles(R))}"/>'

    def any_origin():
        return origin(rotation(), rng.normal(0, 0.3, 3))

    def inertial():
        a, b, c = rng.uniform(0.02, 0.5, 3)                # a solid box, rotated
        R = rotation()
        I = R @ np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) @ R.T / 12
        return (f'<inertial><origin xyz="{_xyz(rng.normal(0, 0.1, 3))}" rpy="{_xyz(rng.uniform(-3, 3, 3))}"/>'
                f'<mass value="{float(rng.uniform(0.2, 3))!r}"/><inertia ' +
                " ".join(f'i{k}="{float(I[r, c])!r}"' for k, (r, c) in
                         (("xx", (0, 0)), ("xy", (0, 1)), ("xz", (0, 2)), ("yy", (1, 1)), ("yz", (1, 2)), ("zz", (2, 2))))
                + "/></inertial>")

    parts, joints, axis = ['<link name="l0"/>'], [], np.array([0.0, 0.0, 1.0])   # axis: the last, its frame
    for i in range(1, n + 1):
        kind = rng.choice(["random", "parallel", "coincident", "crossing"])
        R, p = rotation(), rng.normal(0, 0.3, 3)      # joint frame in the parent (fixed link = last joint frame)
        if kind == "random":
            new = _direction(rng)
        elif kind == "parallel":
            new = R.T @ axis * rng.choice([-1, 1])
        else:                                          # the origin on the last axis's line
            p = axis * rng.normal(0, 0.3)
            new = R.T @ axis * rng.choice([-1, 1]) if kind == "coincident" else _direction(rng)
        jtype = rng.choice(["revolute", "continuous", "prismatic"], p=[0.5, 0.25, 0.25])
        limit = '<limit lower="-1" upper="1" effort="10" velocity="2"/>' if jtype != "continuous" else ""
        parts.append(f'<link name="m{i}"/><joint name="f{i}" type="fixed"><parent link="l{i - 1}"/>'
                     f'<child link="m{i}"/>{origin(np.eye(3), np.zeros(3))}</joint>')
        parts.append(f'<link name="l{i}">{inertial()}</link>')
        parts.append(f'<joint name="j{i}" type="{jtype}"><parent link="m{i}"/><child link="l{i}"/>{origin(R, p)}'
                     f'<axis xyz="{_xyz(new)}"/>{limit}</joint>')
        joints.append(f"j{i}")
        axis = new
    parts.append(f'<link name="side">{inertial()}</link><link name="finger">{inertial()}</link>')
    parts.append(f'<joint name="s" type="fixed"><parent link="l{max(n // 2, 1)}"/><child link="side"/>{any_origin()}</joint>')
    parts.append(f'<joint name="g" type="revolute"><parent link="side"/><child link="finger"/>{any_origin()}'
                 f'<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    parts.append(f'<link name="tip"/><joint name="t" type="fixed"><parent link="l{n}"/><child link="tip"/>{any_origin()}</joint>')
    return '<robot name="random">' + "".join(parts) + "</robot>", joints

def test_random_chains_against_pinocchio(tmp_path):
    """Every serial chain has a modified-DH form: random chains (random, parallel, coincident and
    crossing consecutive axes; revolute, continuous, prismatic joints; fixed links; a side branch with a
    joint locked at 0) converted (200), then tests/reference.py's Pinocchio model of the DH description
    against Pinocchio's parser on the URDF: tip pose, M, inverse dynamics, gravity."""
    from reference import pinocchio_model
    rng = np.random.default_rng(11)
    for k in range(200):
        text, joints = _random_urdf(rng, int(rng.integers(1, 7)))
        path = tmp_path / f"random{k}.urdf"
        path.write_text(text)
        m = urdf.model(path, "tip")
        want = pin_reduced(path, set(joints))
        got = pinocchio_model(m)
        base = pin.SE3(np.array(m.base_rotation), np.array(m.base_position))
        got.jointPlacements[1] = base * got.jointPlacements[1]
        dg, dw = got.createData(), want.createData()
        tip = want.getFrameId("tip", pin.FrameType.BODY)
        for _ in range(3):
            q, qd, qdd = rng.uniform(-2, 2, m.dof), rng.normal(size=m.dof), rng.normal(size=m.dof)
            qw = pin_q(want, q)
            pin.framesForwardKinematics(got, dg, q)
            pin.framesForwardKinematics(want, dw, qw)
            assert np.allclose(dg.oMf[got.getFrameId("tool")].homogeneous, dw.oMf[tip].homogeneous, atol=1e-12), k
            for f in (lambda mm, d, x: pin.crba(mm, d, x), lambda mm, d, x: pin.computeGeneralizedGravity(mm, d, x)):
                assert rel_err(f(got, dg, q), f(want, dw, qw)) < TOL, k
            assert rel_err(pin.rnea(got, dg, q, qd, qdd), pin.rnea(want, dw, qw, qd, qdd)) < TOL, k


@pytest.mark.parametrize("name", ["rediestro", "stanford", "rediestro_wall"])
def test_round_trip_yaml_urdf_yaml(name, tmp_path):
    """A description exported and imported again (world -> tool) is the same robot: tests/reference.py's
    Pinocchio models of both agree (M less the rotor inertia the URDF cannot carry, inverse dynamics,
    gravity, the tool pose), REDIESTRO's twists of -58.31 deg and its wall mounting included."""
    from reference import pinocchio_model
    model = mounted(name) if name in MOUNTS else load_model(robot_path(name))
    path = tmp_path / f"{name}.urdf"
    urdf.write_urdf(model, path)
    again = urdf.model(path, "tool")
    for m in (model, again):
        assert m.gravity == (0.0, 0.0, -9.81)
    a, b = pinocchio_model(model), pinocchio_model(again)
    for pm, m in ((a, model), (b, again)):
        pm.jointPlacements[1] = pin.SE3(np.array(m.base_rotation), np.array(m.base_position)) * pm.jointPlacements[1]
    arm = np.array([l.motor.rotor_inertia for l in model.links])
    da, db = a.createData(), b.createData()
    rng = np.random.default_rng(6)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, model.dof), rng.normal(size=model.dof), rng.normal(size=model.dof)
        pin.framesForwardKinematics(a, da, q)
        pin.framesForwardKinematics(b, db, q)
        assert np.allclose(da.oMf[a.getFrameId("tool")].homogeneous, db.oMf[b.getFrameId("tool")].homogeneous,
                           atol=1e-12)
        assert rel_err(pin.crba(b, db, q), pin.crba(a, da, q) - np.diag(arm)) < TOL
        assert rel_err(pin.rnea(b, db, q, qd, qdd), pin.rnea(a, da, q, qd, qdd) - arm * qdd) < TOL
        assert rel_err(pin.computeGeneralizedGravity(b, db, q), pin.computeGeneralizedGravity(a, da, q)) < TOL
