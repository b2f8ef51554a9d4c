"""Augmented hybrid impedance control: the target acceleration (5.2.2, 5.2.3) and the modified
scheme's online target trajectory and error reference controller (Figure 5.22, Table 5-2).

One subspace (position/force resolved in {C}, or orientation/torque resolved in {Ci}) at a time:

    Xdd^t = M^-1 (-F^e + (I - S) F^d - B (Xd - S Xd^d) - K S (X - X^d)) + S Xdd^d      (5.2.2/5.2.3)

The original AHIC (Figure 5.1) evaluates it at the measured X, Xd and sends it straight to the RR.
The modified AHIC integrates it online as the target trajectory X^t (measured force still enters),
and the ERC tracks that trajectory:  Xdd^r = Xdd^t + Kv (Xd^t - Xd) + Kp (X^t - X).
For orientation "X - X^d" is the orientation error e_o = vect(R R_d^T) = k sin(theta) (3.3.2.2).
"""
from __future__ import annotations

import numpy as np

from .frames import expso3, orientation_error, orthonormalise


def impedance_acceleration(S, M, B, K, Fd, Fe, v, vd, e, ad):
    """(5.2.2)/(5.2.3) for one 3-axis subspace: all arguments are 3-vectors in the subspace's frame;
    e = X - X^d (or e_o), v the velocity (measured for the original AHIC, target for the modified)."""
    S, M, B, K, Fd, Fe, v, vd, e, ad = (np.asarray(x, dtype=float) for x in (S, M, B, K, Fd, Fe, v, vd, e, ad))
    return (-Fe + (1.0 - S) * Fd - B * (v - S * vd) - K * S * e) / M + S * ad


def reference_acceleration(a_t, v_t, v, e_t, kp, kv):
    """Error reference controller (Table 5-2): a_t, v_t target acceleration/velocity, v measured,
    e_t = X^t - X (or vect(R^t R^T))."""
    return np.asarray(a_t) + np.asarray(kv) * (np.asarray(v_t) - v) + np.asarray(kp) * np.asarray(e_t)


class TargetTrajectory:
    """X^t, Xd^t of the modified AHIC, started at the measured pose, integrated over each measured
    period with the previous step's target acceleration (trapezoidal on position; the rotation by
    expm of the mean angular velocity, axes of {C})."""

    def __init__(self, P, V, R, w):
        self.P, self.V, self.R, self.w = (np.array(x, dtype=float) for x in (P, V, R, w))
        self.A = np.zeros(3)
        self.wd = np.zeros(3)

    def advance(self, dt: float):
        if not dt > 0:
            return
        v1 = self.V + dt * self.A
        w1 = self.w + dt * self.wd
        self.P = self.P + 0.5 * dt * (self.V + v1)
        self.V = v1
        self.R = orthonormalise(expso3(0.5 * dt * (self.w + w1)) @ self.R)
        self.w = w1

    def orientation_error(self, R_other):
        return orientation_error(self.R, R_other)
