/* ca.h -- collision avoidance by configuration control (thesis Chapter 3): the interface of ca.c.
 *
 * Compiled into the runtime's cffi module with rt.c, geometry.c and the robot's generated kernels
 * (runtime/core.py); uses RT_N and the kernel macros RT_link_frames / RT_link_kinematics of rt_cfg.h.
 * Python reads these enums and structs through cffi (runtime/avoidance.py); core.py gives cffi this
 * file without its preprocessor lines and with RT_N substituted, so array sizes are integer literals
 * (they equal the enum ca_limits; ca.c checks that at compile time).
 * Units: m, rad, s; every vector in base axes {0}.
 */
#ifndef CA_H
#define CA_H

#include "geometry.h"

enum ca_limits {
    CA_MAX_PRIMS = 32,          /* arm primitives */
    CA_MAX_OBS = 8,             /* obstacles */
    CA_MAX_SELF = 256,          /* self-collision primitive pairs */
    CA_MAX_KNOTS = 16,          /* knots of an obstacle's piecewise-linear path */
    CA_MAX_PAIRS = 512,         /* CA_MAX_PRIMS * CA_MAX_OBS + CA_MAX_SELF */
    CA_MAX_ROWS = 64            /* active collision rows at one instant (ca_rows) */
};

/* One row of the desired tool trajectory (ca_vel_step, ca_run): pose and rates in base axes. */
enum ca_traj_layout {
    CT_P = 0,                   /* desired tool position P^d [m] */
    CT_V = 3,                   /* desired velocity Pdot^d [m/s] */
    CT_R = 6,                   /* desired rotation R^d, row-major */
    CT_W = 15,                  /* desired angular velocity w^d [rad/s] */
    CT_WIDTH = 18
};

/* One log row per step of ca_run; Python names the columns after these enumerators (without CL_).
 * Scalars, then vectors (each up to the next enumerator). */
enum ca_log_scalars {
    CL_t,                       /* time of the step [s] */
    CL_gap_min,                 /* minimum gap over all checked pairs [m] (< 0: overlap) */
    CL_pair_min,                /* its pair index (the pair order of ca_sim) */
    CL_gap_self,                /* minimum gap over the self pairs [m] (1e300 if none) */
    CL_n_active,                /* active collision rows */
    CL_n_overlap,               /* pairs with gap < 0 */
    CL_cond,                    /* condition number of the active rows of [J_P; J_O] (wp, wo > 0) */
    CL_sigma_min,               /* their smallest (min(m, n)-th) singular value */
    CL_wv,                      /* W_v diagonal value used */
    CL_opt_z,                   /* Z of the optimisation task (0 if off) */
    CL_opt_index,               /* its objective: psi (jla-p) or phi = alpha^2 (compatibility); 0 if off */
    CL_angle_z,                 /* Z = angle_c^T q of the joint-combination task (0 if off) */
    CL_SCALARS
};
enum ca_log_vectors {
    CL_q = CL_SCALARS,          /* joint angles at the start of the step */
    CL_qd = CL_q + RT_N,        /* joint rates qdot of the step */
    CL_P = CL_qd + RT_N,        /* tool position */
    CL_Pd = CL_P + 3,           /* desired position */
    CL_ep = CL_Pd + 3,          /* position error P^d - P */
    CL_eo = CL_ep + 3,          /* orientation error e_O = 1/2 sum r_k x r_k^d */
    CL_gap_obs = CL_eo + 3,     /* minimum gap per obstacle (CA_MAX_OBS; unused ones 1e300) */
    CL_WIDTH = CL_gap_obs + 8
};

enum ca_wv_mode { CA_WV_FIXED = 0, CA_WV_TIME_VARYING = 1 };
enum ca_wc_mode { CA_WC_FIXED = 0, CA_WC_COLBAUGH = 1 };
/* The optimisation additional task (2.3.22-2.3.28, THESIS-SPEC B.3, B.6): none, joint-limit avoidance
 * psi = sum_i |k_i x_i|^p, x_i = (q_i - qc_i) / dq_i (2.4.7-2.4.8), or task compatibility: maximise
 * phi = alpha^2 = 1 / (u^T J_P J_P^T u) along the unit u (2.4.15-2.4.16), i.e. psi = -phi. */
enum ca_opt_kind { CA_OPT_NONE = 0, CA_OPT_JLA_P = 1, CA_OPT_COMPATIBILITY = 2 };

/* An arm primitive rigidly attached to a body: body 0 = base {0}, 1..n = link frames (the file's DH
 * convention, as link_frames), n+1 = tool {T}; kind = enum geo_kind; p0, p1, r in the body's axes. */
typedef struct ca_prim { int kind; int body; double p0[3]; double p1[3]; double r; } ca_prim;

/* An obstacle in the base frame: kind = enum geo_kind, p0/p1/r at displacement 0, soi = radius of its
 * sphere of influence (>= r): its rows are active while gap < soi - r. Motion: displacement
 * d(t) = piecewise linear through (kt[j], kx[j]) (held before the first and after the last knot;
 * nknots = 0: none) + amp * sin(omega t + phase) per axis. */
typedef struct ca_obstacle {
    int kind;
    double p0[3];
    double p1[3];
    double r, soi;
    int nknots;
    double kt[16];
    double kx[16][3];
    double amp[3];
    double omega, phase;
} ca_obstacle;

/* The whole velocity-level configuration controller (3.3.7-3.3.11) and its last step's outputs.
 * Pair order (gap[], pair_min): obstacle pairs k * nprim + i (obstacle k, primitive i), then the self
 * pairs j (self_a[j], self_b[j]) at nobs * nprim + j. */
typedef struct ca_sim {
    /* ---- the arm ---- */
    int standard_dh;            /* 1: standard DH (joint k's axis = frame k-1's z); 0: modified (frame k) */
    int prismatic[RT_N];        /* 1: joint k is prismatic */
    int nprim;
    ca_prim prim[32];
    int nself;                  /* self-collision primitive pairs (indices into prim) */
    int self_a[256], self_b[256];
    /* ---- obstacles ---- */
    int nobs;
    ca_obstacle obs[8];
    /* ---- main task (3.3.7): W_P, W_O diagonals, gains K_pp, K_po ---- */
    double wp[3], wo[3], kpp, kpo;
    /* ---- singularity robustness W_v (sec A.3): fixed wv, or min(wv_c / sigma_min, wv_max) ---- */
    int wv_mode;
    double wv, wv_c, wv_max;
    /* ---- joint-limit avoidance (2.4.4) at the velocity level: Zdot_r,i = jl_kc (q_m,i - q_i) ---- */
    int jla;
    double jl_lo[RT_N], jl_hi[RT_N], jl_buf, jl_w0, jl_kc;
    /* ---- collision rows: W_c fixed wc, or Colbaugh (3.3.16) k (1/g^2 - 1/m^2) capped at wc_max,
     *      g >= gap_floor; Zdot_r = -u^T pdot_obstacle + repulsion (margin - gap) ---- */
    int wc_mode;
    double wc, colbaugh_k, wc_max, gap_floor, repulsion;
    double kv_ca;               /* acceleration level (ca_rows level 1): gain on the approach-rate error */
    int avoid_obstacles;        /* 1: obstacle rows (SOCA/MOCA); 0: obstacle gaps only measured */
    int self_collision;         /* 1: self-collision rows (SCA); 0: self gaps only measured */
    double self_margin;         /* self pairs are active while gap < self_margin */
    /* ---- optimisation task (enum ca_opt_kind): Z = N_e^T dpsi/dq (2.3.26), N_e the unit null vector of
     *      the main task's active rows (the rows of [J_P; J_O] with wp / wo > 0; exactly n - 1 of them),
     *      J_c = dZ/dq (2.3.28), Zdot_r = -opt_kz Z, weight opt_w ---- */
    int opt;
    double opt_p;               /* jla-p: the exponent p >= 2 */
    double opt_k[RT_N];         /* jla-p: K_i of (2.4.8) */
    double opt_qc[RT_N];        /* jla-p: centre q_c,i (mid-range) */
    double opt_dq[RT_N];        /* jla-p: range dq_i = q_max,i - q_min,i (> 0) */
    double opt_u[3];            /* compatibility: unit force direction u, base axes */
    double opt_kz, opt_w;
    /* ---- joint-combination task (S4-7 "tool orientation"): Z = angle_c^T q, Zdot_r = angle_k (angle - Z),
     *      weight angle_w; angle_task 0: off ---- */
    int angle_task;
    double angle_c[RT_N], angle, angle_w, angle_k;
    double dt;                  /* step of ca_run; ca_time_step evaluates step k at t = k dt */
    /* ---- outputs of the last ca_rows / ca_vel_step ---- */
    int npairs;
    double gap[512];            /* per pair: the gap if evaluated, else a lower bound (>= its margin and
                                   >= its group's minimum: ca.c collision_rows) */
    double gap_min, gap_self, gap_obs[8];
    int pair_min, n_active, n_overlap;
    double cond, sigma_min, wv_now;
    double P[3], ep[3], eo[3];
    double opt_z, opt_index;    /* the optimisation task's Z and objective (CL_opt_z, CL_opt_index) */
    double angle_z;             /* the joint-combination task's Z */
    /* ---- status: a non-finite result stops ca_run ---- */
    int fault;
    char msg[240];
} ca_sim;

/* JLA weight of a joint at q (2.4.4): w0/4 (1 + cos(pi d / buf)) at distance d inside the buffer of its
 * nearer limit, w0/2 past it, 0 outside the buffers; *qlim receives that limit q_m (q outside). */
double ca_jla_weight(double lo, double hi, double buf, double w0, double q, double *qlim);
/* The six singular values (descending) of a 6 x RT_N row-major J, from the eigenvalues of J J^T
 * (Jacobi). */
void ca_singular_values(const double *J, double *sv);
/* The active additional-task rows at (t, q, qd): the collision rows, then the optimisation row (if
 * opt), then the joint-combination row (if angle_task); J_c rows (row-major, RT_N each), weights w and
 * targets: level 0, velocity targets Zdot_r (qd unused, may be NULL); level 1, acceleration targets
 * -kv_ca (J_c qd - Zdot_r) - Jdot_c qd (qd needed). Returns the number of rows (<= CA_MAX_ROWS) or -1
 * (message in c->msg). JLA is not among them (ca_vel_step and rt.c add it themselves). */
int ca_rows(ca_sim *c, double t, const double *q, const double *qd, int level, double *Jrows, double *w,
            double *target);
/* A material point of `body` (0 base, 1..n link frames, n+1 tool) given in the body's axes (p_local):
 * position p, velocity v, linear Jacobian J (3 x RT_N row-major, zero columns for the joints that do
 * not move the body) and Jdot qd (3), all base axes. Returns 0, or -1 for a body out of range. */
int ca_point_kinematics(const ca_sim *c, const double *q, const double *qd, int body, const double *p_local,
                        double *p, double *v, double *J, double *jdot_qd);
/* The reference of the self-motion-stabilised AHIC (4.3.12-4.3.14, THESIS-SPEC C.1, C.4): with
 * xr = [Xdot^r (3); omega^r (3)], ar = [Xddot^r; omegadot^r] (base axes) and J_e = [J_P; J_O],
 * W_e = diag(wp, wo),
 *   qd_r  = A_v^-1 [J_e^T W_e xr + sum_c J_c^T W_c Zdot_r,c]                                  (2.3.19)
 *   qdd_r = A_v^-1 [J_e^T W_e (ar - Jdot_e qd_r) + Jdot_e^T W_e (xr - J_e qd_r)
 *                   + sum_c J_c^T W_c (Zddot_r,c - Jdot_c qd_r) + (Jdot_c^T W_c + J_c^T Wdot_c)(Zdot_r,c - J_c qd_r)]
 *                                                                                         (4.3.4 "A + B")
 * A_v = J_e^T W_e J_e + sum_c J_c^T W_c J_c + W_v, the sum over every additional task at the velocity
 * level (JLA, collision, optimisation, joint-combination rows); every Jdot, Wdot and Zddot_r is the
 * time derivative along the measured (q, qd) [Q-32] (qdd_r is the exact time derivative of qd_r when
 * qd is the true rate). W_v must be fixed (wv_mode 0). Returns 0 or -1 (message in c->msg). */
int ca_reference(ca_sim *c, double t, const double *q, const double *qd, const double *xr, const double *ar,
                 double *qd_r, double *qdd_r);
/* One velocity-level configuration-control step: qdot. Returns 0, or -1 (message in c->msg). */
int ca_vel_step(ca_sim *c, double t, const double *q, const double *traj_row, double *qdot);
/* The kinematic simulation: nk steps of q += dt qdot from q0, one CL_WIDTH log row each. Returns the
 * number of steps logged (< nk after a fault). */
long ca_run(ca_sim *c, const double *q0, const double *traj, long nk, double dt, double *log);
/* Benchmark: ca_vel_step on n recorded (q, trajectory row) inputs; us[i] = each call's wall time [us].
 * Returns the total. */
double ca_time_step(ca_sim *c, const double *qs, const double *traj, long n, double *us);

#endif
