"""One collision-avoidance step of REDIESTRO for `make bench` (issue 9: <= 20 us median).

A recorded run: runtime.avoidance's velocity-level configuration control (the C loop ca_run) moves the
tool along a straight line past three obstacles placed near the arm (SETUP below; our choice, the
thesis gives no such benchmark), with SOCA/MOCA rows, self-collision rows, JLA and time-varying W_v on.
Then ca_time_step times each ca_vel_step call in C (frames, every arm-obstacle and self pair, the
active rows, the weighted Cholesky solve) on the recorded (q, trajectory row) inputs, and once more
with the obstacles and self pairs switched off (the split: what the pairs and rows cost).
The same recorded steps give the pair set `rediestro-step` of bench/coal_cpp.py (all the pairs of a
step, through ours and through coal).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Start at a bent-elbow configuration and move the tool 0.46 m in 3 s, orientation held; three
# obstacles (scenario units: mm, s) placed where the arm passes or ends (measured: without rows the
# forearm comes to 10 mm of the post, with them 44 mm; rows are active on every step, 7 on average):
# a ball above the end of the tool's path, a post under the forearm's end position and a ball swinging
# beside the upper arm. W_c by Colbaugh's (3.3.16) (a fixed W_c = 100 holds every gap inside its SOI,
# and the tool then misses the line by 0.2 m).
SETUP = {
    "q0_deg": [0, -30, 0, 90, 0, 60, 0],
    "move_mm": [-250, -300, -200],
    "duration_s": 3.0,
    "obstacles": [
        {"name": "ball", "sphere": {"center": [200, 150, 950], "radius": 60}, "soi": 160},
        {"name": "post", "cylinder": {"p0": [350, 100, 300], "p1": [350, 100, 620], "radius": 40}, "soi": 160},
        {"name": "swing", "sphere": {"center": [400, 170, 1100], "radius": 50}, "soi": 180,
         "path": {"amplitude": [0, 100, 0], "frequency_hz": 0.5, "phase_deg": 0}},
    ],
    "settings": {"wc_mode": "colbaugh", "wv_mode": "time-varying", "jla": True, "self_collision": True},
}


@dataclass
class Recorded:
    robot: object
    control: object          # runtime.avoidance.ConfigurationControl
    run: object              # its Run
    traj: np.ndarray         # (nk, CT_WIDTH) trajectory rows


def describe() -> str:
    s = SETUP
    obs = "; ".join(f"{o['name']}: {next(k for k in ('sphere', 'cylinder', 'capsule') if k in o)} r "
                    f"{next(o[k] for k in ('sphere', 'cylinder', 'capsule') if k in o)['radius']} mm, SOI {o['soi']} mm"
                    + (", moving" if "path" in o else "") for o in s["obstacles"])
    return (f"Recorded run (`bench/avoidance.py`): REDIESTRO from q = {s['q0_deg']} deg, the tool moved "
            f"{s['move_mm']} mm in a straight line in {s['duration_s']:g} s (orientation held), velocity-level "
            f"configuration control with collision rows (Colbaugh W_c), self-collision rows, JLA and time-varying "
            f"W_v (runtime.avoidance.Settings otherwise at its defaults); "
            f"three obstacles near the arm ({obs}).")


def record(robot=None) -> Recorded:
    """Run the set-up through the C loop and keep the run."""
    import rdm
    from runtime.avoidance import ConfigurationControl, Settings, line_trajectory
    from runtime.obstacles import parse
    robot = robot if robot is not None else rdm.load("rediestro")
    obstacles = parse(SETUP["obstacles"], "bench/avoidance.py")
    settings = Settings(**SETUP["settings"])
    cc = ConfigurationControl(robot, settings, obstacles)
    q0 = np.radians(SETUP["q0_deg"])
    p0, R0 = robot.forward_kinematics(q0)
    traj = line_trajectory(p0, R0, p0 + np.asarray(SETUP["move_mm"]) / 1000.0, R0, SETUP["duration_s"], settings.dt)
    return Recorded(robot, cc, cc.run(q0, traj), traj)


def _row(shape) -> list:
    """[p0, p1, r] of a runtime.geometry shape (a sphere: its centre twice)."""
    ends = [shape.center, shape.center] if hasattr(shape, "center") else [shape.p0, shape.p1]
    return [*ends[0], *ends[1], shape.radius]


def step_set(rec: Recorded) -> tuple:
    """The pairs of every recorded step (world-placed primitives and obstacles, ca.h's pair order) as
    bench/coal_cpp.py's `rediestro-step` set."""
    from runtime.avoidance import KIND, place_primitives
    from .coal_cpp import step_set as make
    cc, run = rec.control, rec.run
    prims = np.array([[_row(s) for _, s in place_primitives(rec.robot, q)] for q in run.log["q"]])
    obs = np.array([[_row(ob.shape(t)) for ob in cc.obstacles] for t in run.t])
    return make([KIND[p.kind] for p in cc.prims], prims, [KIND[o.kind] for o in cc.obstacles], obs, cc.self_pairs)


NEAR = 0.1      # m: "near" cylinder pairs (6.4 a step in this run; about as many as ca.c's culls pass on)


def distances(rec: Recorded, step: tuple) -> np.ndarray:
    """(S, pairs): the exact gap of every pair at each recorded step (runtime.geometry)."""
    from runtime.geometry import closest_arrays
    ka, kb, A, B, _ = step
    S = len(rec.run.t)
    out, _ = closest_arrays(np.tile(ka, S), A[:S].reshape(-1, 7), np.tile(kb, S), B[:S].reshape(-1, 7))
    return out[:, 0].reshape(S, len(ka))


def near_set(rec: Recorded, step: tuple) -> tuple:
    """The cylinder-cylinder pairs closer than NEAR at the recorded steps, POOL of them taken evenly, as a
    one-pair set: what the geo_closest calls cost that no cheap bound can skip."""
    from .coal_cpp import POOL
    ka, kb, A, B, _ = step
    s, j = np.nonzero((distances(rec, step) < NEAR) & (ka == 2) & (kb == 2))
    pick = np.linspace(0, len(s) - 1, POOL).round().astype(int)
    return np.array([2]), np.array([2]), A[s[pick], j[pick]][:, None], B[s[pick], j[pick]][:, None], False


def measure(rec: Recorded, repeats: int = 9, log=print) -> dict:
    """Median and p99 of ca_vel_step over the recorded steps (ca_time_step: one pass times every step), and
    the same on two copies of the controller: with the rows switched off (every pair still evaluated as
    in the run: ca.c measures the gaps either way) and with no obstacles and no self pairs (frames, main
    task, JLA, W_v, solve only), so that pairs = no rows - no pairs and rows = full - no rows. `repeats`
    interleaved passes of each; the pass with the lowest median counts (as the harness' best round: a
    pass disturbed by other work on the machine does not), every pass's median is kept."""
    from runtime.avoidance import ConfigurationControl
    from rdm.build import CFLAGS
    cc, run = rec.control, rec.run
    qs, traj = run.log["q"], rec.traj[:len(run.t)]
    norows = ConfigurationControl(rec.robot, cc.settings, cc.obstacles)
    norows.c.avoid_obstacles = norows.c.self_collision = 0
    bare = ConfigurationControl(rec.robot, cc.settings, ())
    bare.c.nself = 0
    passes = {"full": [], "no rows": [], "no pairs": []}
    for _ in range(repeats):            # interleaved, so that a disturbance hits all three alike
        for c, key in ((cc, "full"), (norows, "no rows"), (bare, "no pairs")):
            passes[key].append(c.time_step(qs, traj))
    full, rowless, none = (min(passes[k], key=np.median) for k in ("full", "no rows", "no pairs"))
    n_active = run.log["n_active"]
    out = {"setup": describe(), "flags": " ".join(CFLAGS), "steps": len(run.t), "repeats": repeats,
           "median_us": float(np.median(full)), "p99_us": float(np.percentile(full, 99)),
           "pass_medians_us": [float(np.median(x)) for x in passes["full"]],
           "no_rows_median_us": float(np.median(rowless)), "no_pairs_median_us": float(np.median(none)),
           "no_pairs_p99_us": float(np.percentile(none, 99)),
           "active_steps": int(np.sum(n_active > 0)), "rows_mean": float(n_active.mean()),
           "rows_max": int(n_active.max()), "gap_min": float(run.log["gap_min"].min()),
           "overlap_steps": int(np.sum(run.log["n_overlap"] > 0)), "pairs": len(cc.pairs),
           "obstacle_pairs": len(cc.prims) * len(cc.obstacles), "self_pairs": len(cc.self_pairs),
           "max_position_error_m": float(np.max(np.linalg.norm(run.log["ep"], axis=1)))}
    log(f"CA step: median {out['median_us']:.2f} us, p99 {out['p99_us']:.2f} us over the {out['steps']} steps "
        f"(without pairs {out['no_pairs_median_us']:.2f} us)")
    return out
