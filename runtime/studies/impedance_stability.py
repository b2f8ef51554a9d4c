"""`rdm sweep impedance-stability`: the stability region of the 1-D impedance loop with the sensor
loop's delay (Sec. 6.3.1.1, Fig. 6.2; THESIS-SPEC D.1), simulated and against the analysis.

The loop (6.3.7): s^2 X + 2 xi w_n e^{-2 T_s s} s X + w_n^2 e^{-2 T_s s} X = F, i.e. the normalised
impedance x'' = f - 2 xi w_n x'(t - 2 T_s) - w_n^2 x(t - 2 T_s): position and rate reach the
impedance law 2 T_s late (T_s = 5 ms, the AHIC's sampling period). `point` simulates it in time from
x = 1 at rest (f = 0): steps of h = T_s / substeps, the delayed feedback known at both ends of each
step and the double integrator integrated exactly for the input linear in between (error O(h^2)),
advanced a whole delay 2 T_s at a time (the block's inputs are all in the past). It is classified
stable when the peak |x| of the run's last quarter is below the peak of the quarter before
(a decaying dominant mode), unstable when above or when |x| passes 1e6.

The analysis replaces the delay by the Pade approximant (1 - s T_s) / (1 + s T_s); the
characteristic equation (6.3.8) a3 s^3 + a2 s^2 + a1 s + a0 with a3 = T_s, a2 = 1 - 2 xi w_n T_s,
a1 = 2 xi w_n - w_n^2 T_s, a0 = w_n^2 is stable iff every coefficient is positive and
a2 a1 > a3 a0 (the complete Routh conditions); the thesis' (6.3.9) keeps only a2 > 0 and a1 > 0,
and the third condition bounds w_n T_s < [(1 + 2 xi^2) - sqrt(1 + 4 xi^4)] / (2 xi) (0.382 for
xi = 1, not 0.5). `exact_delay_bound` is the exact region of (6.3.7) itself: its characteristic
quasi-polynomial s^2 + (2 xi w_n s + w_n^2) e^{-2 T_s s} has roots on the imaginary axis s = j u w_n
only for u^2 = 2 xi^2 + sqrt(4 xi^4 + 1), first at 2 T_s w_n u = atan(2 xi u), below which (at
T_s = 0 the loop is stable for xi > 0) it is stable. The simulation decides against both: it agrees
with the exact region (the test), and disagrees with the Pade region between the two bounds
(e.g. xi = 1: 64.8 < w_n < 76.4 rad/s), which the summary's `agreement` measures.

Each point also simulates the digital loop the controller runs (`simulate_sampled`): the impedance
law evaluated every T_s on measurements delay_samples periods old (default 2, the 2 T_s of (6.3.7)),
its output held over the period; `stable_sampled` is classified the same way and checked against
the spectral radius of that loop's transition matrix (`sampled_stable`, exact). The hold adds about
T_s / 2 to the delay, so its region is smaller still (xi = 1: 51.6 rad/s).
"""
from __future__ import annotations

import math

import numpy as np

from rdm.errors import RdmInputError

DEFAULTS = {"T_s": 0.005, "duration_s": 20.0, "substeps": 10, "delay_samples": 2}
PARAMS = {"omega_n", "xi"} | set(DEFAULTS)           # the point's parameters (grid or set:)
BLOWUP = 1e6


def routh_stable(omega_n: float, xi: float, T_s: float) -> bool:
    """The complete Routh conditions of (6.3.8)."""
    a3, a2, a1, a0 = T_s, 1.0 - 2.0 * xi * omega_n * T_s, 2.0 * xi * omega_n - omega_n ** 2 * T_s, omega_n ** 2
    return a3 > 0 and a2 > 0 and a1 > 0 and a0 > 0 and a2 * a1 > a3 * a0


def thesis_stable(omega_n: float, xi: float, T_s: float) -> bool:
    """(6.3.9) as printed: w_n < 2 xi / T_s and w_n < 1 / (2 xi T_s)."""
    return omega_n < 2.0 * xi / T_s and omega_n < 1.0 / (2.0 * xi * T_s)


def routh_bound(xi: float, T_s: float) -> float:
    """The largest stable w_n of the Pade loop: [(1 + 2 xi^2) - sqrt(1 + 4 xi^4)] / (2 xi T_s)."""
    return ((1.0 + 2.0 * xi * xi) - math.sqrt(1.0 + 4.0 * xi ** 4)) / (2.0 * xi * T_s)


def exact_delay_bound(xi: float, T_s: float) -> float:
    """The largest stable w_n of (6.3.7) with the exact delay 2 T_s."""
    u = math.sqrt(2.0 * xi * xi + math.sqrt(4.0 * xi ** 4 + 1.0))
    return math.atan(2.0 * xi * u) / (2.0 * T_s * u)


def simulate(omega_n: float, xi: float, T_s: float, duration_s: float, substeps: int) -> tuple[np.ndarray, float]:
    """(x at every step from t = 0, the step h) of (6.3.7) from x = 1 at rest."""
    h = T_s / substeps
    return _run(omega_n, xi, h, 2 * substeps, int(math.ceil(duration_s / (2 * substeps * h))), hold=False), h


def simulate_sampled(omega_n: float, xi: float, T_s: float, duration_s: float, delay: int) -> np.ndarray:
    """x_k of the digital loop from x = 1 at rest: the impedance law evaluated every T_s on
    measurements `delay` periods old, u_k = -2 xi w_n v_{k-delay} - w_n^2 x_{k-delay}, held over
    the period (zero-order hold) on the double integrator (integrated exactly)."""
    return _run(omega_n, xi, T_s, delay, int(math.ceil(duration_s / (delay * T_s))), hold=True)


def _run(omega_n, xi, h, D, blocks, hold: bool) -> np.ndarray:
    """x'' = u(t), u from x and x' D steps of h earlier, advanced D steps at a time (the block's
    inputs are all in the past): u held over each step, or linear between the steps' ends."""
    X = np.ones(D * (blocks + 1) + 1)                  # X[0..D]: the history at rest, t <= 0
    V = np.zeros_like(X)
    c1, c0 = 2.0 * xi * omega_n, omega_n ** 2
    for b in range(D, D * (blocks + 1), D):
        u = -c1 * V[b - D:b + 1] - c0 * X[b - D:b + 1]     # the inputs at steps b .. b + D
        u0, u1 = u[:-1], (u[:-1] if hold else u[1:])
        V[b + 1:b + D + 1] = V[b] + np.cumsum(0.5 * h * (u0 + u1))
        X[b + 1:b + D + 1] = X[b] + np.cumsum(h * V[b:b + D] + h * h * (2.0 * u0 + u1) / 6.0)
        if abs(X[b + D]) > BLOWUP or not math.isfinite(X[b + D]):
            return X[D:b + D + 1]
    return X[D:]


def sampled_matrix(omega_n: float, xi: float, T_s: float, delay: int) -> np.ndarray:
    """The digital loop's transition matrix on [x_k, v_k, x_{k-1}, v_{k-1}, ..., x_{k-delay}, v_{k-delay}]."""
    n = 2 * (delay + 1)
    A = np.zeros((n, n))
    c1, c0 = 2.0 * xi * omega_n, omega_n ** 2
    A[0, 0], A[0, 1], A[1, 1] = 1.0, T_s, 1.0                       # x + T v, v
    A[0, 2 * delay] -= 0.5 * T_s * T_s * c0                         # + T^2/2 u_k
    A[0, 2 * delay + 1] -= 0.5 * T_s * T_s * c1
    A[1, 2 * delay] -= T_s * c0                                     # + T u_k
    A[1, 2 * delay + 1] -= T_s * c1
    A[2:, :-2] += np.eye(n - 2)                                     # the shift of the history
    return A


def sampled_stable(omega_n: float, xi: float, T_s: float, delay: int) -> bool:
    """Spectral radius of the digital loop below 1."""
    return bool(np.abs(np.linalg.eigvals(sampled_matrix(omega_n, xi, T_s, delay))).max() < 1.0)


def sampled_bound(xi: float, T_s: float, delay: int, top: float) -> float:
    """The largest stable w_n of the digital loop below `top` (bisection from the stable w_n -> 0)."""
    lo, hi = 1e-6 / T_s, top
    if sampled_stable(hi, xi, T_s, delay):
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if sampled_stable(mid, xi, T_s, delay) else (lo, mid)
    return lo


def classify(x: np.ndarray) -> tuple[bool, float]:
    """(stable, growth): growth = peak |x| of the last quarter / peak of the quarter before."""
    if not np.all(np.isfinite(x)) or np.abs(x).max() > BLOWUP:
        return False, math.inf
    q = len(x) // 4
    late, before = np.abs(x[3 * q:]).max(), np.abs(x[2 * q:3 * q]).max()
    growth = late / before if before > 0 else (0.0 if late == 0 else math.inf)
    return bool(growth < 1.0), float(growth)


def check(params: dict):
    for k in params:
        if k not in PARAMS:
            raise RdmInputError(k, "not a parameter of impedance-stability (its parameters: "
                                   f"{', '.join(sorted(PARAMS))})")
    for k in ("omega_n", "xi"):
        if k not in params:
            raise RdmInputError(k, "missing: the grid or set: must give it")


def point(params: dict, seed) -> dict:
    """One (omega_n, xi): simulated and analytic stability (the table's columns)."""
    check(params)
    p = {**DEFAULTS, **params}
    w, xi, T_s = float(p["omega_n"]), float(p["xi"]), float(p["T_s"])
    if w <= 0 or xi <= 0 or T_s <= 0 or p["duration_s"] <= 0:
        raise RdmInputError("omega_n", f"omega_n, xi, T_s and duration_s must be > 0, got {w:g}, {xi:g}, {T_s:g}, "
                                       f"{p['duration_s']:g}")
    sub, d = int(p["substeps"]), int(p["delay_samples"])
    if sub < 1 or sub != p["substeps"]:
        raise RdmInputError("substeps", f"expected an integer >= 1, got {p['substeps']!r}")
    if d < 1 or d != p["delay_samples"]:
        raise RdmInputError("delay_samples", f"expected an integer >= 1, got {p['delay_samples']!r}")
    stable, growth = classify(simulate(w, xi, T_s, float(p["duration_s"]), sub)[0])
    sampled, _ = classify(simulate_sampled(w, xi, T_s, float(p["duration_s"]), d))
    return {"stable_simulated": stable, "stable_analytic": routh_stable(w, xi, T_s),
            "stable_thesis": thesis_stable(w, xi, T_s), "stable_exact_delay": w < exact_delay_bound(xi, T_s),
            "growth": growth, "stable_sampled": sampled, "stable_sampled_analytic": sampled_stable(w, xi, T_s, d)}


def report(cols: list, data: list, spec, out) -> dict:
    """agreement (simulated = analytic, over the points done), agreement_exact_delay (simulated =
    the exact region), agreement_sampled (the digital loop simulated = its spectral radius),
    agreement_sampled_routh (the digital loop simulated = the Routh region), and the figure
    NAME.png: the simulated points of (6.3.7) over (xi, omega_n) with the (6.3.9), Routh, exact
    and digital-loop curves."""
    from .table import pyplot, save_figure
    ix = {c: i for i, c in enumerate(cols)}
    done = [r for r in data if r[ix["status"]] == "done"]
    agree = [r[ix["stable_simulated"]] == r[ix["stable_analytic"]] for r in done]
    agree_x = [r[ix["stable_simulated"]] == r[ix["stable_exact_delay"]] for r in done]
    agree_s = [r[ix["stable_sampled"]] == r[ix["stable_sampled_analytic"]] for r in done]
    agree_sr = [r[ix["stable_sampled"]] == r[ix["stable_analytic"]] for r in done]
    p = {**DEFAULTS, **spec.fixed}
    T_s, d = float(p["T_s"]), int(p["delay_samples"])
    top = 2.0 / T_s

    def frac(v):
        return sum(v) / len(v) if v else None
    extra = {"agreement": frac(agree), "agreement_exact_delay": frac(agree_x),
             "agreement_sampled": frac(agree_s), "agreement_sampled_routh": frac(agree_sr),
             "T_s": T_s, "delay_samples": d,
             "bounds_omega_n": {f"xi={xi:g}": {"thesis_6_3_9": min(2 * xi / T_s, 1 / (2 * xi * T_s)),
                                               "routh": routh_bound(xi, T_s), "exact_delay": exact_delay_bound(xi, T_s),
                                               "sampled": sampled_bound(xi, T_s, d, top)}
                                for xi in (0.5, 0.7, 1.0, 2.0)}}
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for flag, colour, label in ((True, "tab:green", "simulated stable"), (False, "tab:red", "simulated unstable")):
        pts = [(r[ix["xi"]], r[ix["omega_n"]]) for r in done if r[ix["stable_simulated"]] is flag]
        if pts:
            ax.scatter(*zip(*pts), s=9, c=colour, label=label, alpha=0.7)
    xs = [r[ix["xi"]] for r in done] or [0.1, 3.0]
    xi = np.linspace(min(xs), max(xs), 300)
    ax.plot(xi, 2 * xi / T_s, "k--", lw=1, label="(6.3.9): $\\omega_n = 2\\xi/T_s$")
    ax.plot(xi, 1 / (2 * xi * T_s), "k:", lw=1.3, label="(6.3.9): $\\omega_n = 1/(2\\xi T_s)$")
    ax.plot(xi, [routh_bound(v, T_s) for v in xi], "b-", lw=1.6, label="complete Routh (Pade)")
    ax.plot(xi, [exact_delay_bound(v, T_s) for v in xi], "m-", lw=1.6, label="exact delay $e^{-2T_s s}$")
    ax.plot(xi[::6], [sampled_bound(v, T_s, d, top) for v in xi[::6]], "c-", lw=1.4,
            label=f"digital loop: hold, measurements {d} $T_s$ old")
    ws = [r[ix["omega_n"]] for r in done] or [0, 250]
    ax.set_ylim(0, max(ws) * 1.05)
    ax.set_xlabel("$\\xi$")
    ax.set_ylabel("$\\omega_n$ [rad/s]")
    ag = extra["agreement"]
    ax.set_title(f"Fig. 6.2: the loop (6.3.7) at $T_s$ = {T_s * 1000:g} ms, simulated; agreement with the "
                 f"Routh region {'-' if ag is None else f'{ag:.3f}'}", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    extra["plots"] = [save_figure(fig, out / f"{spec.study}.png")]
    return extra
