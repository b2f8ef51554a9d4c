"""Find a robot (a file or a bundled name), import its generated module and wrap its C functions as
numpy-facing methods.

Every method takes array-likes of ints or floats (positionally or by keyword), checks their shapes,
and returns new float64 arrays. Callers in a loop can pass preallocated C-contiguous float64 arrays
with ``out=`` (a tuple when there are several outputs): nothing is allocated or copied then (the
zero-copy fast path). Batches: any input given as an (N, size) stack makes the call N rows looped in
C (the other inputs stacks of the same N rows, or single vectors used by every row), every output
stacked (N, ...) (out= of exactly that shape), each row bit for bit the single call's; ``workers=``
splits the rows over that many threads (the GIL released). The methods are `rdm/fastcall.c` objects
calling the C functions of the cffi extension through their addresses (one vectorcall, inputs read in
place); `Robot.lib` / `Robot.ffi` expose the raw cffi functions. A function the generator refused
for a robot (manifest "refused") is an attribute that raises the recorded reason when called.
"""
from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path
import numpy as np

from . import build, generate as gen
from .derive.chain import chain
from .derive.functions import BY_NAME, REGRESSOR_FRICTION
from .derive.regressor import kinematics_difference, physical_names, physical_values
from .errors import RdmInputError
from .model import RobotModel, load_model
from .urdf import resolve

OPTIONAL_ZERO = {"wrench"}
BUNDLED = Path(str(files("rdm") / "robots"))       # robots/ of the checkout, shipped as rdm/robots


def bundled_robots() -> list:
    return sorted(p.stem for p in BUNDLED.glob("*.yaml"))


def resolve_robot(arg) -> Path:
    """An existing path as given; else a bundled robot by name ('rediestro', 'planar3', 'stanford').
    A missing path that looks like a file (a folder or a .yaml suffix) is returned as given, so that
    reading it reports the file; any other unknown name is an RdmInputError naming the bundled robots."""
    p = Path(arg)
    if os.path.lexists(p):
        return p
    if str(arg) in bundled_robots():
        return BUNDLED / f"{arg}.yaml"
    if len(p.parts) > 1 or p.suffix in (".yaml", ".yml"):
        return p
    raise RdmInputError("robot", f"no file or bundled robot named {str(arg)!r} "
                                 f"(bundled: {', '.join(bundled_robots())})")


def user_cache() -> Path:
    """${XDG_CACHE_HOME:-~/.cache}/rdm/generated."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    return (Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache") / "rdm" / "generated"


def default_out(path) -> Path:
    """The generated/ folder of a robot, absolute (so a later change of directory cannot move it): for
    a bundled robot the source checkout's generated/, or when rdm is an installed package the user's
    cache (`user_cache`); for any other file or a RobotModel ./generated."""
    if not isinstance(path, RobotModel):
        robots = BUNDLED.resolve()
        if Path(path).resolve().parent == robots:
            checkout = robots.parent
            return checkout / "generated" if (checkout / "pyproject.toml").is_file() else user_cache()
    return Path(gen.DEFAULT_OUT).resolve()


def _text_signature(inputs) -> str:
    args = [f"{p.name}=None" if p.name in OPTIONAL_ZERO else p.name for p in inputs]
    return f"({', '.join(args)}, *, out=None, workers=None)"


def _doc(spec, n: int, p: int | None = None) -> str:
    """The method's docstring: the spec's doc and thesis reference, each argument's shape and meaning."""
    ins = [(p.name, str(p.shape), p.doc + ("; None = zero" if p.name in OPTIONAL_ZERO else ""))
           for p in spec.inputs(n)]
    outs = [(port.name, str(port.shape), port.doc) for port in spec.out_ports(n, p)]
    w0, w1 = (max(len(row[c]) for row in ins + outs) for c in (0, 1))
    ins, outs = ([f"  {nm:<{w0}}  {shape:<{w1}}  {doc}" for nm, shape, doc in rows] for rows in (ins, outs))
    if len(outs) == 1:
        returns, out = "Returns a new float64 array:", "a preallocated C-contiguous float64 array of this shape"
    else:
        returns = "Returns a tuple of new float64 arrays:"
        out = "a tuple of preallocated C-contiguous float64 arrays of these shapes"
    return "\n".join([spec.doc, f"Thesis: {spec.thesis}.", "", "Arguments (ints or floats):", *ins, "",
                      returns, *outs, "", f"out= takes {out} to fill and return instead.", "",
                      "Batch: inputs stacked (N, size) (or single, used by every row) give outputs stacked",
                      "(N, ...), looped in C; workers=k splits the rows over k threads (default 1)."])


class BaseParameters:
    """The base inertial parameters theta of the regressor (Y theta = M qdd_r + C qd_r + G): `names`,
    `values` for the description's data, and `regrouping` {name: [[coefficient, physical parameter],
    ...]} (Khalil's XX..ZZ, MX, MY, MZ, M of link j about its joint frame origin, joint axes, Ia the rotor
    armature; with `friction`, FV and FC: the motors' viscous and Coulomb coefficients)."""

    def __init__(self, model: RobotModel, manifest: dict):
        self._model = model
        self.names = tuple(manifest["names"])
        self.values = np.array(manifest["values"], float)
        self.regrouping = manifest["regrouping"]
        self.friction = bool(manifest.get("friction", False))

    def of(self, model: RobotModel) -> np.ndarray:
        """theta (p,) for another RobotModel with the same kinematics (`rdm.model.parse` /
        `load_model`): its physical parameters regrouped as `regrouping` says. RdmInputError naming
        the field if its kinematics differ."""
        if not isinstance(model, RobotModel):
            raise RdmInputError("model", f"expected an rdm.model.RobotModel, got {type(model).__name__}")
        wrong = kinematics_difference(chain(self._model), chain(model))
        if wrong:
            raise RdmInputError(wrong[0], f"{wrong[1]} from {self._model.name}'s: not the same regressor",
                                model.name)
        psi = dict(zip(physical_names(model.dof, self.friction), physical_values(model, self.friction)))
        return np.array([sum(c * psi[p] for c, p in self.regrouping[name]) for name in self.names])

    def __repr__(self):
        return f"<rdm.BaseParameters of {self._model.name}: p = {len(self.names)}>"


class RefusedFunction:
    """A function the generator refused for this robot: calling it raises RdmInputError with the reason."""

    def __init__(self, qualname: str, reason: str):
        self.__name__ = qualname.rsplit(".", 1)[1]
        self.__qualname__ = qualname
        self.reason = reason
        self.__doc__ = f"Not generated for this robot: {reason}"

    def __call__(self, *args, **kwargs):
        raise RdmInputError(self.__qualname__, f"refused at generation: {self.reason}")

    def __repr__(self):
        return f"<rdm refused function {self.__qualname__}: {self.reason}>"


class Robot:
    """The compiled kernels of one robot (see `rdm.derive.functions.SPECS` for the API)."""

    def __init__(self, model: RobotModel, directory: Path):
        self.model = model
        self.directory = Path(directory)
        self.manifest = gen.read_manifest(self.directory)
        so = self.directory / self.manifest["extension"]
        mod = build.import_module(so, self.manifest["module"])
        self.ffi, self.lib = mod.ffi, mod.lib
        self.dof = self.n = model.dof
        self.name = model.name
        self.backend = self.manifest["backend"]
        theta = self.manifest.get("base_parameters")
        self.base_parameters = BaseParameters(model, theta) if theta else None
        Kernel = build.fastcall_module(self.directory.parent.parent).Kernel
        for fname, info in self.manifest["functions"].items():
            setattr(self, fname, self._wrap(fname, info, Kernel))
        for fname, reason in self.manifest.get("refused", {}).items():
            setattr(self, fname, RefusedFunction(f"{self.name}.{fname}", reason))

    def _wrap(self, fname, info, Kernel):
        """A `rdm/fastcall.c` Kernel bound to the C function of the cffi module, its argument names and
        shapes from the function's Spec (checked against the manifest's flat sizes and shapes)."""
        spec = BY_NAME.get(fname)
        if fname == "regressor" and self.base_parameters.friction:
            spec = REGRESSOR_FRICTION
        if spec is None:
            raise RdmInputError("manifest", f"unknown function {fname!r}", str(self.directory))
        p = len(self.base_parameters.names) if self.base_parameters else None
        ins, outs = spec.inputs(self.n), spec.out_ports(self.n, p)
        for key, ports in (("inputs", ins), ("outputs", outs)):
            expected = [[p.name, p.size] for p in ports]
            if [list(a) for a in info[key]] != expected:
                raise RdmInputError("manifest", f"{fname} {key}: {info[key]}, the generator's are {expected}",
                                    str(self.directory))
        shapes = gen.port_shapes(spec, self.n, p)
        if info.get("shapes") != shapes:
            raise RdmInputError("manifest", f"{fname} shapes: {info.get('shapes')}, the generator's are {shapes}",
                                str(self.directory))
        addr = int(self.ffi.cast("uintptr_t", self.ffi.addressof(self.lib, info["symbol"])))
        defaults = tuple(np.zeros(p.size) if p.name in OPTIONAL_ZERO else None for p in ins)
        return Kernel(addr, fname, f"{self.name}.{fname}", tuple(p.name for p in ins + outs),
                      tuple(p.size for p in ins), tuple(p.shape for p in outs), defaults,
                      RdmInputError, _doc(spec, self.n, p), _text_signature(ins))

    def body_index(self, body) -> int:
        """0 for the base, i for link i (1..n), n+1 for the tool: an index or a body name of the
        collision model ('base', a link name, 'tool')."""
        names = ["base", *(l.name for l in self.model.links), "tool"]
        if isinstance(body, str):
            if body not in names:
                raise RdmInputError("body", f"unknown body {body!r} (bodies: {', '.join(names)})")
            return names.index(body)
        if not 0 <= int(body) <= self.n + 1:
            raise RdmInputError("body", f"{body} is not 0 (base) .. {self.n + 1} (tool)")
        return int(body)

    def _point_jacobian(self, o, R, i, p):
        """J_ij^c of the point p on body i from the link_frames o, R (3.3.13-3.3.14): column k <= i is
        z_k x (p - o_k) (revolute) or z_k (prismatic), 0 beyond i; joint k's axis is z and origin of
        frame k (modified DH) or frame k-1 (standard DH; the base for k = 1)."""
        J = np.zeros((3, self.n))
        first = 0 if self.model.convention == "modified" else -1
        for k, link in enumerate(self.model.links[:min(i, self.n)]):
            f = k + first
            ok, zk = (o[f], R[f][:, 2]) if f >= 0 else (np.zeros(3), np.array([0.0, 0.0, 1.0]))
            J[:, k] = np.cross(zk, p - ok) if link.revolute else zk
        return J

    def point_jacobian(self, q, body, r):
        """(p, J): position [3] and Jacobian J_ij^c [3][n] (3.3.13-3.3.14, base axes) of the material
        point r (in the axes of body's frame: `body_index`, frames of `link_frames`) at q. The
        reference the runtime's C follows."""
        i, r = self.body_index(body), np.asarray(r, float)
        if i == 0:
            return r.copy(), np.zeros((3, self.n))
        o, R = self.link_frames(q)
        p = o[i - 1] + R[i - 1] @ r
        return p, self._point_jacobian(o, R, i, p)

    def point_kinematics(self, q, qd, body, r):
        """(p, pdot, J, Jdot_qd) of the material point r of body (as `point_jacobian`) at (q, qd), from
        one link_kinematics call: p = o_i + R_i r, pdot = v_i + w_i x (p - o_i),
        J-dot q-dot = a_i + wd_i x (p - o_i) + w_i x (w_i x (p - o_i)) (the acceleration at qdd = 0)."""
        i, r = self.body_index(body), np.asarray(r, float)
        if i == 0:
            return r.copy(), np.zeros(3), np.zeros((3, self.n)), np.zeros(3)
        frames = self.link_kinematics(q, qd)
        o, R, w, v, wd, a = (x[i - 1] for x in frames)
        arm = R @ r
        w_arm = np.cross(w, arm)
        J = self._point_jacobian(frames[0], frames[1], i, o + arm)
        return o + arm, v + w_arm, J, a + np.cross(wd, arm) + np.cross(w, w_arm)

    def __repr__(self):
        return f"<rdm.Robot {self.name}: {self.n} dof, {self.backend}, {self.directory}>"


def generate_robot(robot, backend: str = "casadi", out=None, quiet: bool = True, level: int = gen.DEFAULT_LEVEL,
                   force: bool = False, regressor_friction: bool = False, tip: str | None = None,
                   base: str | None = None, functions=None):
    """(model, build directory) of a robot (a description file, a URDF with `tip` and optionally
    `base` selecting its chain: `rdm.urdf.resolve`, a bundled robot's name or a RobotModel), generated
    into `out` (default `default_out`) unless cached; `force` lets generation exceed
    rdm.generate.MAX_DOF joints; `regressor_friction` adds the friction columns to the regressor (its
    own build); `functions` limits the build to those of the API (default all; its own build)."""
    robot = resolve(robot, tip, base)
    if isinstance(robot, RobotModel):
        model, source = robot, robot.name
    else:
        robot = resolve_robot(robot)
        model, source = load_model(robot), str(robot)
    out = Path(out).resolve() if out is not None else default_out(robot)
    return model, gen.generate(model, backend=backend, out=out, quiet=quiet, source=source, level=level,
                               force=force, regressor_friction=regressor_friction, functions=functions)


def load(robot, backend: str = "casadi", out=None, quiet: bool = True, level: int = gen.DEFAULT_LEVEL,
         force: bool = False, regressor_friction: bool = False, tip: str | None = None,
         base: str | None = None, functions=None) -> Robot:
    """Load a robot, generating and compiling its kernels if needed (cached; `generate_robot`).

    `robot` is a description file, a URDF (`tip` its tool link, `base` its base link, default the
    URDF's root: the chain base -> tip, `rdm.urdf.resolve`), a bundled robot's name
    (`bundled_robots()`) or a RobotModel; `out` the generated/ folder (default `default_out`); `level`
    one of rdm.derive.chain.LEVELS (default DEFAULT_LEVEL, everything); `force` allows more than rdm.generate.MAX_DOF joints;
    `regressor_friction` builds the regressor with the 2n friction columns FV (qd_j), FC (sgn(qd_j))
    after theta's, their values the motors' viscous and coulomb (keyed apart: its own cache entry);
    `functions` builds only those of the API (names as in the README's table, e.g. all but the
    derivative kernels for a long chain; keyed apart)."""
    return Robot(*generate_robot(robot, backend, out, quiet, level, force, regressor_friction, tip, base, functions))
