/* rt_api.h -- the runtime's C interface: the table layouts, one state struct and its functions.
 *
 * The one source of the layouts: rt.c uses the enums below, and Python reads the same enums from this
 * file through cffi (runtime/layout.py). runtime/core.py gives cffi this file without its preprocessor
 * lines and with RT_N, the robot's dof, and RT_P, its number of base inertial parameters (the
 * regressor's columns), substituted.
 */
#ifndef RT_API_H
#define RT_API_H

/* Most RK4 steps the plant takes between two controller instants, most contact points of the tool,
 * most holes of the peg-in-hole block (runtime.config reads them). */
enum rt_limits { RT_MAX_SUBSTEPS = 100000, RT_MAX_CONTACT_POINTS = 8, RT_MAX_HOLES = 4 };

/* One row of the segment table (a fifth-order TG segment, A.2.2.1): times, subtask flags, the
 * segment's impedance [position(3), orientation(3)] and the coefficients c0..c5 of the six
 * polynomials (P in {C}, then the angle-axis vector K of ^C R_T, Appendix C). */
enum rt_seg_layout {
    SG_T0 = 0,                  /* start time [s] */
    SG_T1 = 1,                  /* final time [s] */
    SG_PF = 2,                  /* position/force subtask enabled (1.0) */
    SG_OF = 3,                  /* orientation/torque subtask enabled (1.0) */
    SG_S = 4,                   /* selection vector S[6]: 1 position/orientation, 0 force/torque */
    SG_M = SG_S + 6,            /* desired inertia M[6] */
    SG_B = SG_M + 6,            /* desired damping B[6] */
    SG_K = SG_B + 6,            /* desired stiffness K[6] */
    SG_F = SG_K + 6,            /* desired force/torque F[6] */
    SG_C = SG_F + 6,            /* coefficients c0..c5 of each of the 6 polynomials */
    SG_WIDTH = SG_C + 36
};

/* The output of rt_tg_eval: the segment index and the desired pose and rates at t. */
enum rt_tg_layout {
    TG_SEG = 0,                 /* active segment (0-based) */
    TG_P = 1, TG_V = TG_P + 3, TG_A = TG_V + 3,         /* P^d, Pd^d, Pdd^d in {C} */
    TG_K = TG_A + 3, TG_KD = TG_K + 3, TG_KDD = TG_KD + 3, /* K, K-dot, K-ddot (angle-axis vector) */
    TG_WIDTH = TG_KDD + 3
};

/* The controller modes (rt_sim.mode). */
enum rt_mode { RT_ORIGINAL = 0, RT_MODIFIED = 1, RT_JOINT_PID = 2, RT_SLOTINE_LI = 3, RT_LDPD = 4 };

/* One row of the LDPD joint task (mode RT_LDPD): a rest-to-rest segment over [t0, t1], the coefficients
 * c0..c5 of each joint's fifth-order polynomial in tau = t - t0 (runtime.trajectory.quintic). */
enum rt_jseg_layout { JS_T0 = 0, JS_T1 = 1, JS_C = 2, JS_WIDTH = 2 + 6 * RT_N };

/* One row of the joint reference table of the joint PID mode (mode 2): time, then q_ref and qd_ref. */
enum rt_jref_layout { JR_t = 0, JR_q = 1, JR_qd = 1 + RT_N, JR_WIDTH = 1 + 2 * RT_N };

/* One log row per controller instant; rt_run writes it, Python names the columns after these
 * enumerators (without LG_). Scalars, then vectors (each up to the next enumerator). */
enum rt_log_scalars {
    LG_t, LG_seg, LG_nstuck,
    LG_gap_min,                 /* minimum gap over the checked collision pairs [m] (NaN without CA) */
    LG_pair_min,                /* its pair (index in the ca_sim's pair order; -1 without CA) */
    LG_n_active,                /* active collision rows in the RR */
    LG_SCALARS
};
enum rt_log_vectors {
    LG_q = LG_SCALARS,          /* joint angles of the plant */
    LG_qd = LG_q + RT_N,        /* joint rates of the plant */
    LG_qm = LG_qd + RT_N,       /* measured angles (encoders) */
    LG_qdm = LG_qm + RT_N,      /* measured rates (finite differences) */
    LG_tau_cmd = LG_qdm + RT_N, /* controller torque command */
    LG_tau = LG_tau_cmd + RT_N, /* applied torque (after the actuators) */
    LG_qdd_t = LG_tau + RT_N,   /* joint target acceleration of the RR */
    LG_P = LG_qdd_t + RT_N,     /* tool position in {C} */
    LG_Pd = LG_P + 3,           /* desired position in {C} */
    LG_Pt = LG_Pd + 3,          /* target position X^t in {C} */
    LG_eo = LG_Pt + 3,          /* orientation error vect(^C R_T R_d^T) */
    LG_F = LG_eo + 3,           /* true force robot -> environment in {C} */
    LG_Fm = LG_F + 3,           /* measured force in {C} */
    LG_q_ref = LG_Fm + 3,       /* joint reference of the joint PID / LDPD (modes 2, 4; the measured angles otherwise) */
    LG_qd_r = LG_q_ref + RT_N,  /* reference rate qd_r (slotine-li, 2.3.19; 0 otherwise) */
    LG_s = LG_qd_r + RT_N,      /* s = qd_m - qd_r (slotine-li, 4.3.13; 0 otherwise) */
    LG_q_d = LG_s + RT_N,       /* joint reference q_d (LDPD, joint PID; the measured angles otherwise) */
    LG_qd_d = LG_q_d + RT_N,    /* its rate qd_d (LDPD, joint PID; the measured rates otherwise) */
    LG_F2 = LG_qd_d + RT_N,     /* true force of the second contact point on its surface, base axes */
    LG_a_hat = LG_F2 + 3,       /* parameter estimates a^ (slotine-li; 0 otherwise), RT_P base parameters */
    LG_N = LG_a_hat + RT_P,     /* true moment robot -> environment about the tool point, axes of {C} */
    LG_Nm = LG_N + 3,           /* measured moment, axes of {C} */
    LG_WIDTH = LG_Nm + 3
};

/* One recorded controller input of rt_time_ctrl (the benchmark's replay). */
enum rt_replay_layout {
    RP_t = 0, RP_dt = 1,        /* time, measured period [s] */
    RP_qm = 2,                  /* measured angles */
    RP_qdm = RP_qm + RT_N,      /* measured rates */
    RP_wt = RP_qdm + RT_N,      /* measured wrench, tool axes */
    RP_WIDTH = RP_wt + 6
};

typedef struct rt_sim {
    /* ---- task: nseg rows of SG_WIDTH doubles (enum rt_seg_layout) ---- */
    int nseg;
    double *seg;
    /* ---- constraint frame {C} in the base {R1} (5.2.2, Figure 5.2) ---- */
    double RC[9];
    double pC[3];
    /* ---- controller ---- */
    int mode;                   /* enum rt_mode: 0 original AHIC (Figure 5.1), 1 modified (Figure 5.22), 2 joint
                                   PID, 3 Slotine-Li AHIC (4.3.3-4.3.4), 4 LDPD (5.4.2.2) */
    double kp[6], kv[6];        /* error reference controller gains, [position, orientation] */
    double lam;                 /* velocity damping of the RR (5.4.2/5.4.3) */
    double wp[3], wo[3];        /* RR task weights Wp, Wo (diagonals) */
    double wv[RT_N];            /* RR singularity-robustness weight Wv (diagonal) */
    int friccomp;               /* friction compensation tau2 (5.2.15), f^ = fc_scale (Fc sgn + Fv qd) */
    double fc_coul[RT_N], fc_visc[RT_N], fc_vdead, fc_scale;
    int jla;                    /* joint-limit avoidance (2.4.1.3, 5.2.5) */
    double jl_lo[RT_N], jl_hi[RT_N], jl_buf, jl_w0, jl_kp, jl_kv;
    struct ca_sim *ca;          /* collision-avoidance rows in the RR (ca_rows, level 1), NULL: none */
    double dt_max;              /* longest period the integrators accept (E.2.1) */
    /* joint PID (mode 2, Appendix D): njref rows of JR_WIDTH doubles (enum rt_jref_layout), gains,
     * anti-windup bound |Ki I| <= pid_imax [N m]; pid_vref 1: D term on qd_ref - qdm, 0: on -qdm */
    int njref;
    const double *jref;
    double pid_kp[RT_N], pid_ki[RT_N], pid_kd[RT_N], pid_imax[RT_N];
    int pid_vref;
    double pid_int[RT_N];       /* controller state: the integral I of the joint error [rad s] */
    /* LDPD (mode 4, 5.4.2.2): njseg rows of JS_WIDTH doubles (enum rt_jseg_layout), gains Kp, Kv */
    int njseg;
    const double *jseg;
    double ld_kp[RT_N], ld_kv[RT_N];
    /* Slotine-Li AHIC (mode 3, 4.3.12-4.3.19): Lambda [position, orientation] (4.3.12), K_D (4.3.14),
     * the reference by configuration control (ca_reference of `ca`, required in this mode), the
     * adaptation (adapt 1, 4.3.19) a^-dot = -Gamma Y^T s with Gamma = diag(gamma), each a^_k projected
     * onto [a_lo_k, a_hi_k]; a_hat: the parameter estimates (fixed when adapt is 0). The caller's
     * arrays of RT_P doubles (Y: RT_N x RT_P, the regressor's workspace). */
    double lam_x[6], kd[RT_N];
    int adapt;
    double *gamma, *a_lo, *a_hi, *a_hat, *Y;
    /* controller state: target trajectory X^t (modified AHIC, Table 5-2; the ACT of mode 3, 4.3.10) */
    int c_init;
    double Pt[3], Vt[3], At[3], Rt[9], Wt[3], Wdt[3];
    /* controller outputs of the last step */
    double c_tau[RT_N], c_qdd[RT_N], c_qref[RT_N], c_qd_d[RT_N], c_qd_r[RT_N], c_s[RT_N];
    double c_P[3], c_Pd[3], c_Rd[9], c_F[6];
    int c_seg;
    long c_steps, c_dt_clamped;
    /* ---- plant ---- */
    int kinematic;              /* 1: arm + inverse dynamics replaced by double integrators (Fig 5.4) */
    double h_max;               /* longest RK4 step [s] */
    int friction;
    double f_coul[RT_N], f_brk[RT_N], f_visc[RT_N], v_eps, v_s;
    int actuators;
    double kt[RT_N], imax[RT_N], amp_gain, dac_vmax;
    int dac_bits;
    int encoders;
    double cpr[RT_N];
    double q_lo[RT_N], q_hi[RT_N];
    /* environment: plane spring/damper with Coulomb friction (s_k, s_c, s_mu per contact point) at
     * the tool point, or at cp_n points cp (tool axes, RT_MAX_CONTACT_POINTS at most: a plate's
     * corners, H6-5); external force on the tool */
    int surface, cp_n;
    double s_pt[3], s_n[3], s_k, s_c, s_mu, s_vreg, cp[3 * RT_MAX_CONTACT_POINTS];
    double x_t0, x_t1, x_f[3];
    /* peg in hole (H6-7, Strawman II): a block {H} (rotation ph_R, origin ph_o on its top surface, base)
     * with ph_nh holes along z_H at ph_xy[2 j] (H axes), each a bore of radius ph_rh and depth ph_depth
     * under a 45 deg chamfer of outer radius ph_rc[j]; the peg along the tool x axis from its tip at the
     * tool point: a cone head from radius ph_tip to ph_rp over ph_cone, the shank to ph_len, a flange of
     * radius ph_rf there; penalty contact (ph_k N/m per contact, ph_c, Coulomb ph_mu regularised by
     * ph_vreg) at the peg's rings and the flange's rim (rt_contact_wrench) */
    int ph, ph_nh;
    double ph_R[9], ph_o[3], ph_xy[2 * RT_MAX_HOLES], ph_rc[RT_MAX_HOLES], ph_rh, ph_depth;
    double ph_tip, ph_rp, ph_cone, ph_len, ph_rf, ph_k, ph_c, ph_mu, ph_vreg;
    /* second contact (S4-5, 4.3.5b-4.3.9): the point c2_p (axes of link c2_body, 1..n; its kinematics by
     * ca_point_kinematics of `ca`, required then) on the plane (c2_pt, unit normal c2_n out of it,
     * stiffness c2_k, damping c2_c; no friction); F2 its force robot -> surface (base axes) at the last
     * measurement. c2_task 1: the additional task Z = c2_n^T (p - c2_pt) in the RR of mode 0,
     * Zdd^t = S Zdd^d - (B (Zd - S Zd^d) + K S (Z - Z^d) - (1 - S) F^d + F^e) / M (4.3.6b), Z^d = c2_zd at
     * rest, S = c2_sel, M, B, K = c2_m, c2_b, c2_kz, F^d = c2_fd, F^e = c2_n^T F2, weight c2_w. */
    int c2, c2_body, c2_task;
    double c2_p[3], c2_pt[3], c2_n[3], c2_k, c2_c, c2_m, c2_b, c2_kz, c2_fd, c2_sel, c2_w, c2_zd;
    double F2[3];
    /* plant state */
    double t, q[RT_N], qd[RT_N], tau_app[RT_N], qdd_cmd[RT_N];
    int stuck[RT_N];
    double dir[RT_N];
    double Fb[6];               /* true wrench robot -> environment, base axes, at t */
    /* ---- JR3 force/torque sensor ---- */
    int fs_stage;               /* 0 raw, 1..4: 500, 125, 31.25, 7.81 Hz */
    double fs_rate, fs_alpha[4], fs_range[6], fs_noise[6], fs_nan_at;
    int fs_bits, fs_overload_fault, fs_noise_raw;   /* fs_noise_raw 1: noise on the 8 kHz samples, 0: on the reading */
    double fs_y[5][6], fs_tlast, fs_Flast[6];
    long fs_tick;
    unsigned long long rng;
    /* ---- measurement (encoders + finite differences) ---- */
    double qm_prev[RT_N], qdm_prev[RT_N], tm_prev;
    /* ---- status: the first fault, the time it was detected, what went wrong ---- */
    int fault;
    double fault_t;
    char msg[240];
} rt_sim;

/* the building blocks, callable on their own (tests) */
int rt_finite(double x);       /* from the bit pattern: -ffast-math folds isfinite() (rt.c) */
void rt_orient_err(const double *A, const double *B, double *e);
void rt_expso3(const double *phi, double *R);
void rt_orthonormalise(double *R);
int rt_chol_solve(double *A, int m, double *b);
void rt_contact_wrench(const rt_sim *s, double t, const double *p, const double *R, const double *v,
                       const double *w, double *Fb);
/* the loop */
void rt_reset(rt_sim *s, double t0, const double *q0, const double *qd0);
void rt_tg_eval(const rt_sim *s, double t, double *out);
int rt_ctrl_step(rt_sim *s, double t, double dt, const double *qm, const double *qdm, const double *wt, double *tau);
void rt_plant_accel(rt_sim *s, double t, const double *q, double *qd, const double *tau, int determine, double *qdd);
int rt_plant_advance(rt_sim *s, double t1);
void rt_encode(const rt_sim *s, const double *q, double *qm);
void rt_actuate(const rt_sim *s, const double *tau_cmd, double *tau);
void rt_measure(rt_sim *s, double t, double *qm, double *qdm, double *wt);
long rt_run(rt_sim *s, const double *tk, long nk, double *log);
double rt_time_ctrl(rt_sim *s, const double *rows, long n, double *us);

#endif
