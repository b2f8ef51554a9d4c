"""The Slotine-Li regressor Y(q, qd, qd_r, qdd_r) over the base inertial parameters theta:
Y theta = M(q) qdd_r + C(q, qd) qd_r + G(q) (4.3.4; Slotine & Li, "On the adaptive control of robot
manipulators", IJRR 1987), C the Christoffel matrix of coriolis.py, M with the rotor armature.

The torque is linear in the link parameters (Khalil's XX..ZZ, MX, MY, MZ, M about the joint frame
origin, and the armature Ia), so column k of Y is that torque on a chain whose only non-zero parameter
is the k-th one, set to 1: the same mass_matrix, coriolis_matrix and gravity derivations as every other
kernel, the zero parameters folding away whole terms. theta is found in two steps:

1. `chain.base_parameters`' regrouping (linear, so its matrix A follows from unit chains): the
   candidates are the regrouped entries A can make non-zero;
2. the candidates whose torque columns are zero or linearly dependent on earlier ones (numerically, on
   random states: Gautier's method, "Numerical calculation of the base inertial parameters of robots",
   1991) are regrouped into those: theta_i = candidate_i + sum_d beta_di candidate_d.

`base_parameters(ch).matrix` maps the physical parameters to theta (theta = T psi), whose rows are the
regrouping the manifest and header list.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from .algebra import add, dot
from .chain import DEFAULT_LEVEL, Chain, Joint, base_parameters as regroup
from .coriolis import coriolis_matrix
from .dynamics import gravity, mass_matrix
from .kinematics import JointTrig

NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia")
_J = {0: (0, 0), 1: (0, 1), 2: (0, 2), 3: (1, 1), 4: (1, 2), 5: (2, 2)}
ROWS_PER_CANDIDATE = 2   # the rank test's random states give twice as many rows (n each) as candidates
RANK_TOL = 1e-9          # relative: a column with a residual below this is dependent
COEF_TOL = 1e-12         # regrouping coefficients below this are rounding noise


def _vector(jt: Joint) -> list:
    """The 11 parameters of a joint, in NAMES order."""
    return [jt.j[r][k] for r, k in _J.values()] + list(jt.ms) + [jt.mass, jt.armature]


def _with(jt: Joint, values) -> Joint:
    """jt with its 11 parameters replaced by `values` (NAMES order)."""
    J = [[0.0] * 3 for _ in range(3)]
    for k, (r, c) in _J.items():
        J[r][c] = J[c][r] = float(values[k])
    return replace(jt, j=tuple(map(tuple, J)), ms=tuple(float(x) for x in values[6:9]), mass=float(values[9]),
                   armature=float(values[10]))


def _unit(ch: Chain, index: int) -> Chain:
    """The chain whose only non-zero parameter is number `index` (joint index // 11, NAMES order)."""
    joints = []
    for j, jt in enumerate(ch.joints):
        v = [0.0] * len(NAMES)
        if j == index // len(NAMES):
            v[index % len(NAMES)] = 1.0
        joints.append(_with(jt, v))
    return replace(ch, joints=tuple(joints))


def physical_names(n: int) -> list:
    return [f"{p}{j + 1}" for j in range(n) for p in NAMES]


def torque(ch: Chain, B, trig: JointTrig, qd, qd_r, qdd_r) -> list:
    """M(q) qdd_r + C(q, qd) qd_r + G(q) (armature in M) on the chain's link parameters."""
    M = mass_matrix(ch, B, trig)
    C = coriolis_matrix(ch, B, trig, qd)
    G = gravity(ch, B, trig)
    return [add(dot(M[i], qdd_r), dot(C[i], qd_r), G[i]) for i in range(ch.n)]


@dataclass(frozen=True)
class BaseParameters:
    names: tuple          # theta's names: the candidate each one is kept as
    candidates: tuple     # index (into physical_names) of each theta's candidate entry
    matrix: np.ndarray    # p x 11n: theta = matrix @ psi, psi the physical parameters (physical_names)
    values: np.ndarray    # theta for the chain's own parameters

    def regrouping(self, n: int) -> dict:
        """{name: [[coefficient, physical parameter], ...]}, the non-zero terms of each theta."""
        phys = physical_names(n)
        return {name: [[float(c), phys[k]] for k, c in enumerate(row) if c != 0.0]
                for name, row in zip(self.names, self.matrix)}


def _numeric_columns(ch: Chain, candidates, rng) -> np.ndarray:
    from ..symbolic.numeric import NumericBackend
    n = ch.n
    rows = []
    for _ in range(-(-ROWS_PER_CANDIDATE * len(candidates) // n)):
        q = rng.uniform(-math.pi, math.pi, n)
        qd, qd_r, qdd_r = (rng.normal(0.0, 1.0, n) for _ in range(3))
        B = NumericBackend()
        trig = JointTrig(ch, B, list(q))
        rows.append(np.array([[float(x) for x in torque(_unit(ch, c), B, trig, list(qd), list(qd_r), list(qdd_r))]
                              for c in candidates]).T)
    return np.vstack(rows)


def base_parameters(ch: Chain) -> BaseParameters:
    """theta of the chain (module docstring); the same at every optimisation level."""
    return _base_parameters(replace(ch, level=DEFAULT_LEVEL))


@functools.cache
def _base_parameters(ch: Chain) -> BaseParameters:
    n, k = ch.n, len(NAMES)
    phys = np.array([x for jt in ch.joints for x in _vector(jt)])
    # A: physical -> regrouped entries, column by column (chain.base_parameters is linear)
    A = np.array([[x for jt in regroup(_unit(ch, i)).joints for x in _vector(jt)] for i in range(n * k)]).T
    A[np.abs(A) < COEF_TOL] = 0.0
    candidates = [i for i in range(n * k) if np.any(A[i])]
    W = _numeric_columns(ch, candidates, np.random.default_rng(20261216))
    scale = max(1.0, float(np.max(np.abs(W))))
    kept, K = [], []
    for col, c in enumerate(candidates):
        w = W[:, col]
        if kept:
            beta, *_ = np.linalg.lstsq(W[:, kept], w, rcond=None)
            residual = w - W[:, kept] @ beta
        else:
            beta, residual = np.zeros(0), w
        if np.max(np.abs(residual)) > RANK_TOL * scale:
            kept.append(col)
            K.append(np.eye(len(candidates))[col])
        else:
            for b, row in zip(beta, K):
                row[col] = b if abs(b) > COEF_TOL else 0.0
    T = np.array(K) @ A[candidates]
    T[np.abs(T) < COEF_TOL] = 0.0
    names = tuple(physical_names(n)[candidates[c]] for c in kept)
    return BaseParameters(names, tuple(candidates[c] for c in kept), T, T @ phys)


def regressor(ch: Chain, B, q, qd, qd_r, qdd_r) -> list:
    """Y (n x p, by rows): column k the torque of the chain with theta's k-th candidate alone at 1."""
    trig = JointTrig(ch, B, q)
    cols = [torque(_unit(ch, c), B, trig, qd, qd_r, qdd_r) for c in base_parameters(ch).candidates]
    return [[col[i] for col in cols] for i in range(ch.n)]
