/* rt.c -- inner loop of the runtime: modified/original AHIC controller step and the REDIESTRO plant.
 *
 * Compiled together with the generated kernels (<robot>.c) by runtime/core.py; rt_cfg.h (written
 * there) maps RT_<kernel> to <robot>_<kernel> and defines RT_N. Python does the set-up (task
 * parsing, trajectory coefficients, parameters), logging and plots; this file is the one
 * implementation of what the loop runs:
 *   TG            rt_tg_eval                          (5.2.1, A.2.2.1, Appendix C)
 *   AHIC + ERC    ahic_modified, ahic_original        (5.2.2-5.2.3, Table 5-2, Figures 5.1/5.22)
 *   Slotine-Li    slotine_li (+ ca_reference of ca.c)  (4.3.3-4.3.4: self-motion-stable, adaptive AHIC; mode 3)
 *   RR + JLA + CA rr_solve (+ ca_jla_weight, ca_rows of ca.c), rt_chol_solve (5.2.4-5.2.7, 5.4.3, 2.4.4)
 *   joint PID     joint_pid, joint_reference              (Sec. 3.4, Appendix D; mode 2)
 *   LDPD          ldpd, joint_task_reference          (5.4.2.2, Fig 5.16; mode 4)
 *   ID            inverse_dynamics                    (5.2.13-5.2.15)
 *   plant         rt_plant_accel, rk4_step, rt_contact_wrench, rt_actuate, rt_encode (5.4.1, Tables B-5/B-6)
 *   JR3 sensor    sensor_advance, sensor_read         (6.3.3, Table B-6)
 * The tests (tests/test_runtime_*.py) check each by another method: closed forms, finite
 * differences, energy, the laws each must satisfy, the generated kernels. C99, no allocation, no globals.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <stdio.h>
#include <time.h>
#include "rt_cfg.h"
#include "rt_api.h"
#include "ca.h"

#define N RT_N
#define RT_PI 3.14159265358979323846
/* A joint without stiction (breakaway torque f_brk = 0) can hold no torque: its holding torque |f_h| is
 * divided by this stand-in, so it breaks away before any joint with stiction (largest |f_h| first); the
 * quotient stays finite for |f_h| up to 1.8e8 N m, beyond any actuator's torque. */
#define RT_ZERO_BREAKAWAY_NM 1e-300

/* Finiteness from the IEEE 754 binary64 bit pattern (exponent field all ones: inf, or NaN if the
 * fraction is not zero), not isfinite()/isnan(): -ffast-math (-ffinite-math-only) lets the compiler
 * assume every double is finite and fold those to constants, which would silence every fault check. */
static uint64_t bits_of(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u;
}

int rt_finite(double x) { return (bits_of(x) >> 52 & 0x7ff) != 0x7ff; }

static const char *nonfinite_name(double x)
{
    return bits_of(x) << 12 ? "NaN" : (bits_of(x) >> 63 ? "-inf" : "+inf");
}

/* ------------------------------------------------------------------ small linear algebra */

static void mv3(const double *R, const double *x, double *y)         /* y = R x */
{
    int i;
    for (i = 0; i < 3; i++) y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2];
}

static void mtv3(const double *R, const double *x, double *y)        /* y = R^T x */
{
    int i;
    for (i = 0; i < 3; i++) y[i] = R[i] * x[0] + R[3 + i] * x[1] + R[6 + i] * x[2];
}

static void mm3(const double *A, const double *B, double *C)         /* C = A B */
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

static void mtm3(const double *A, const double *B, double *C)        /* C = A^T B */
{
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            C[3 * i + j] = A[i] * B[j] + A[3 + i] * B[3 + j] + A[6 + i] * B[6 + j];
}

/* e = vect(A B^T) = k sin(theta) of the rotation taking B to A (3.3.2.2, C.6) */
void rt_orient_err(const double *A, const double *B, double *e)
{
    double E[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            E[3 * i + j] = A[3 * i] * B[3 * j] + A[3 * i + 1] * B[3 * j + 1] + A[3 * i + 2] * B[3 * j + 2];
    e[0] = 0.5 * (E[7] - E[5]);
    e[1] = 0.5 * (E[2] - E[6]);
    e[2] = 0.5 * (E[3] - E[1]);
}

/* R = expm([phi]x) (Rodrigues, C.4) */
void rt_expso3(const double *phi, double *R)
{
    double th2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2], a, b, th;
    if (th2 < 1e-16) {
        a = 1.0 - th2 / 6.0;
        b = 0.5 - th2 / 24.0;
    } else {
        th = sqrt(th2);
        a = sin(th) / th;
        b = (1.0 - cos(th)) / th2;
    }
    R[0] = 1.0 - b * (phi[1] * phi[1] + phi[2] * phi[2]);
    R[4] = 1.0 - b * (phi[0] * phi[0] + phi[2] * phi[2]);
    R[8] = 1.0 - b * (phi[0] * phi[0] + phi[1] * phi[1]);
    R[1] = -a * phi[2] + b * phi[0] * phi[1];
    R[3] = a * phi[2] + b * phi[0] * phi[1];
    R[2] = a * phi[1] + b * phi[0] * phi[2];
    R[6] = -a * phi[1] + b * phi[0] * phi[2];
    R[5] = -a * phi[0] + b * phi[1] * phi[2];
    R[7] = a * phi[0] + b * phi[1] * phi[2];
}

void rt_orthonormalise(double *R)                                /* Gram-Schmidt on rows */
{
    double n;
    int j;
    n = sqrt(R[0] * R[0] + R[1] * R[1] + R[2] * R[2]);
    for (j = 0; j < 3; j++) R[j] /= n;
    n = R[0] * R[3] + R[1] * R[4] + R[2] * R[5];
    for (j = 0; j < 3; j++) R[3 + j] -= n * R[j];
    n = sqrt(R[3] * R[3] + R[4] * R[4] + R[5] * R[5]);
    for (j = 0; j < 3; j++) R[3 + j] /= n;
    R[6] = R[1] * R[5] - R[2] * R[4];
    R[7] = R[2] * R[3] - R[0] * R[5];
    R[8] = R[0] * R[4] - R[1] * R[3];
}

/* Solve A x = b for the m x m SPD matrix A (row-major, stride m) by Cholesky A = L L^T,
 * L y = b, L^T x = y (5.2.6-5.2.7). A is overwritten by L. Returns 0, or -1 if not positive definite. */
int rt_chol_solve(double *A, int m, double *b)
{
    int i, j, k;
    double s;
    for (j = 0; j < m; j++) {
        s = A[j * m + j];
        for (k = 0; k < j; k++) s -= A[j * m + k] * A[j * m + k];
        if (!rt_finite(s) || !(s > 0.0)) return -1;      /* a NaN pivot too, under -ffast-math */
        A[j * m + j] = sqrt(s);
        for (i = j + 1; i < m; i++) {
            s = A[i * m + j];
            for (k = 0; k < j; k++) s -= A[i * m + k] * A[j * m + k];
            A[i * m + j] = s / A[j * m + j];
        }
    }
    for (i = 0; i < m; i++) {
        s = b[i];
        for (k = 0; k < i; k++) s -= A[i * m + k] * b[k];
        b[i] = s / A[i * m + i];
    }
    for (i = m - 1; i >= 0; i--) {
        s = b[i];
        for (k = i + 1; k < m; k++) s -= A[k * m + i] * b[k];
        b[i] = s / A[i * m + i];
    }
    return 0;
}

/* The first fault stops the run: its code, the time it was detected and what went wrong. */
static void set_fault(rt_sim *s, int code, double t, const char *what)
{
    if (s->fault) return;
    s->fault = code;
    s->fault_t = t;
    snprintf(s->msg, sizeof s->msg, "%s", what);
}

/* Fault (code 5) naming the first joint whose `what` (e.g. "rate qd") is not finite; returns -1 then. */
static int check_joints(rt_sim *s, double t, const double *x, const char *what)
{
    int i;
    char b[120];
    for (i = 0; i < N; i++)
        if (!rt_finite(x[i])) {
            snprintf(b, sizeof b, "joint %d %s is %s (plant diverged)", i + 1, what, nonfinite_name(x[i]));
            set_fault(s, 5, t, b);
            return -1;
        }
    return 0;
}

static double sgn(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

/* uniform in [-1, 1) (xorshift64*) */
static double urand(unsigned long long *st)
{
    unsigned long long x = *st;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *st = x;
    return (double)((x * 2685821657736338717ULL) >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* ------------------------------------------------------------------ trajectory generator */

/* x, x-dot, x-ddot at tau of x(tau) = sum c_i tau^i (TgFifth, Figure A.8); the rates times `moving`. */
static void quintic_eval(const double *c, double tau, double moving, double *x, double *v, double *acc)
{
    *x = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
    *v = moving * (c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5]))));
    *acc = moving * (2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5])));
}

/* The time tau = t - t0 into the segment [t0, t1], clamped to [0, t1 - t0]; returns the factor of the
 * rates: 1 while the segment runs (before it too: the rates at tau = 0 are zero), 0 once it has ended. */
static double segment_clock(double t0, double t1, double t, double *tau)
{
    double T = t1 - t0;
    *tau = t - t0;
    if (*tau < 0.0) *tau = 0.0;
    if (*tau >= T) {
        *tau = T;
        return 0.0;
    }
    return 1.0;
}

/* The TG of fifth-order segments: out (enum rt_tg_layout) = [segment, P^d, Pd^d, Pdd^d, K, K-dot,
 * K-ddot], positions in {C}, K the angle-axis vector of the desired {T} orientation in {C} (A.2.2.1,
 * Appendix C). Before a segment's start its initial pose holds; after the last one its final pose,
 * with zero rates. */
void rt_tg_eval(const rt_sim *s, double t, double *out)
{
    int a, k = 0;
    const double *g;
    double tau, moving;
    while (k < s->nseg - 1 && t >= s->seg[k * SG_WIDTH + SG_T1]) k++;
    g = s->seg + k * SG_WIDTH;
    moving = segment_clock(g[SG_T0], g[SG_T1], t, &tau);
    out[TG_SEG] = k;
    for (a = 0; a < 3; a++) {
        quintic_eval(g + SG_C + 6 * a, tau, moving, out + TG_P + a, out + TG_V + a, out + TG_A + a);
        quintic_eval(g + SG_C + 6 * (3 + a), tau, moving, out + TG_K + a, out + TG_KD + a, out + TG_KDD + a);
    }
}

/* ------------------------------------------------------------------ controller step
 * One control period of Figure 5.22 (modified AHIC) or Figure 5.1 (original AHIC), module by module:
 *   measured_task_state   kinematics at the measured state, resolved in {C} / {Ci} (5.2.2, Figure 5.2)
 *   tg_desired            TG: the desired motion and the active segment's impedance (A.2.2.1, App. C)
 *   ahic_modified         AHIC: online target trajectory X^t (Table 5-2), then ERC
 *   ahic_original         AHIC at the measured state, straight to the RR (5.2.2, 5.2.3)
 *   rr_solve              RR at the acceleration level + JLA, Cholesky (5.2.4-5.2.7, 5.4.3, 2.4.4)
 *   inverse_dynamics      ID: the linearising inner loop + friction compensation (5.2.13-5.2.15)
 */

void rt_reset(rt_sim *s, double t0, const double *q0, const double *qd0)
{
    int i;
    s->t = t0;
    for (i = 0; i < N; i++) {
        s->q[i] = q0[i];
        s->qd[i] = qd0[i];
        s->tau_app[i] = 0.0;
        s->qdd_cmd[i] = 0.0;
        s->stuck[i] = 0;
        s->dir[i] = 0.0;
        s->pid_int[i] = 0.0;
    }
    s->c_init = 0;
    s->c_steps = 0;
    s->c_dt_clamped = 0;
    s->fault = 0;
    s->fault_t = t0;
    s->msg[0] = 0;
    memset(s->fs_y, 0, sizeof s->fs_y);
    memset(s->fs_Flast, 0, sizeof s->fs_Flast);
    s->fs_tlast = t0;
    s->fs_tick = (long)floor(t0 * s->fs_rate);
    s->tm_prev = t0;
}

/* The measured state in the frames of the hybrid task (5.2.2, Figure 5.2). */
typedef struct {
    double p[3], R[9], J[6 * N], jdot_qd[6];  /* tool pose, Jacobian, Jdot qdot (base {R1}) */
    double P[3], V[3], Rct[9], w[3];          /* position and velocity in {C}, ^C R_T, omega in {Ci} */
    double fb[6], Fe[3], Ne[3];               /* measured wrench in base axes; force in {C}, moment in {Ci} */
} task_state;

/* The TG's desired motion at t and the active row of the segment table. */
typedef struct {
    const double *seg;                        /* the active segment (enum rt_seg_layout) */
    double tg[TG_WIDTH];                      /* P^d, Pd^d, Pdd^d, K, K-dot, K-ddot (rt_tg_eval) */
    double Rd[9], wd[3], wdd[3];              /* ^C R_d = exp([K]x), omega^d, omega-dot^d in {Ci} */
} desired_motion;

/* The measured period (E.2.1): <= 0 or non-finite holds the integrators, longer than dt_max clamps. */
static double measured_period(rt_sim *s, double dt)
{
    if (!rt_finite(dt) || !(dt > 0.0)) dt = 0.0;
    if (dt > s->dt_max) {
        dt = s->dt_max;
        s->c_dt_clamped++;
    }
    return dt;
}

/* Forward kinematics, Jacobian and Jdot qdot at the measured state (RED_PosJacDjac_tool, 5.2.4);
 * position and force resolved in {C}, orientation, angular velocity and moment in {Ci} (axes of {C}). */
static void measured_task_state(const rt_sim *s, const double *qm, const double *qdm, const double *wt,
                                task_state *x)
{
    double d[3], v[3], o[3];
    int i, j;
    RT_pose_jacobian_jdot(qm, qdm, x->p, x->R, x->J, x->jdot_qd);
    for (i = 0; i < 3; i++) d[i] = x->p[i] - s->pC[i];
    mtv3(s->RC, d, x->P);
    for (i = 0; i < 3; i++) {
        v[i] = 0.0;
        o[i] = 0.0;
        for (j = 0; j < N; j++) {
            v[i] += x->J[i * N + j] * qdm[j];
            o[i] += x->J[(3 + i) * N + j] * qdm[j];
        }
    }
    mtv3(s->RC, v, x->V);
    mtv3(s->RC, o, x->w);
    mtm3(s->RC, x->R, x->Rct);
    mv3(x->R, wt, x->fb);
    mv3(x->R, wt + 3, x->fb + 3);
    mtv3(s->RC, x->fb, x->Fe);
    mtv3(s->RC, x->fb + 3, x->Ne);
}

/* TG: the desired pose and rates at t (rt_tg_eval); omega, omega-dot from the angle-axis rates
 * (ddAA2alpha, Appendix C). */
static void tg_desired(const rt_sim *s, double t, desired_motion *d)
{
    rt_tg_eval(s, t, d->tg);
    d->seg = s->seg + (int)d->tg[TG_SEG] * SG_WIDTH;
    rt_expso3(d->tg + TG_K, d->Rd);
    RT_angle_axis_rates(d->tg + TG_K, d->tg + TG_KD, d->tg + TG_KDD, d->wd, d->wdd);
}

/* The second contact (S4-5): the point's position, velocity, linear Jacobian J (3 x N), Jdot qd (a) and
 * its force F robot -> surface (base axes) from the plane spring/damper (no adhesion, no friction). */
typedef struct { double p[3], v[3], J[3 * N], a[3], F[3]; } contact_point;

static void second_contact(const rt_sim *s, const double *q, const double *qd, contact_point *c)
{
    double d = 0.0, vn = 0.0, fn;
    int i;
    ca_point_kinematics(s->ca, q, qd, s->c2_body, s->c2_p, c->p, c->v, c->J, c->a);
    for (i = 0; i < 3; i++) {
        d += (c->p[i] - s->c2_pt[i]) * s->c2_n[i];
        vn += c->v[i] * s->c2_n[i];
    }
    fn = d < 0.0 ? -s->c2_k * d - s->c2_c * vn : 0.0;
    if (fn < 0.0) fn = 0.0;
    for (i = 0; i < 3; i++) c->F[i] = -fn * s->c2_n[i];
}

/* tau += J^T F of the second contact point (the plant's -J^T F, the controller's compensation 4.3.9) */
static void add_point_force(const contact_point *c, double sign, double *tau)
{
    int i;
    for (i = 0; i < N; i++) tau[i] += sign * (c->J[i] * c->F[0] + c->J[N + i] * c->F[1] + c->J[2 * N + i] * c->F[2]);
}

/* The impedance law (5.2.2)/(5.2.3) for one subspace of segment g (o = 0: position/force in {C},
 * o = 3: orientation/torque in {Ci}):
 *   Xdd^t = M^-1 (-F^e + (I - S) F^d - B (Xd - S Xd^d) - K S e) + S Xdd^d,   e = X - X^d (e_o). */
static void impedance_acceleration(const double *g, int o, const double *Fe, const double *v, const double *vd,
                                   const double *e, const double *ad, double *acc)
{
    const double *S = g + SG_S + o, *M = g + SG_M + o, *B = g + SG_B + o, *K = g + SG_K + o, *F = g + SG_F + o;
    int i;
    for (i = 0; i < 3; i++)
        acc[i] = (-Fe[i] + (1.0 - S[i]) * F[i] - B[i] * (v[i] - S[i] * vd[i]) - K[i] * S[i] * e[i]) / M[i] + S[i] * ad[i];
}

/* The target trajectory X^t of the modified AHIC (Table 5-2), also the ACT of the Slotine-Li AHIC
 * (4.3.10-4.3.11): integrated over the measured period with the previous step's target acceleration
 * (trapezoidal on position, the rotation by the exponential of the mean angular velocity), then the
 * impedance law evaluated at X^t with the measured force gives the next target acceleration. */
static void target_advance(rt_sim *s, double dt, const task_state *x, const desired_motion *d)
{
    double ep[3], eo[3];
    int i;
    if (dt > 0.0) {
        double phi[3], dR[9], Rn[9];
        for (i = 0; i < 3; i++) {
            double v1 = s->Vt[i] + dt * s->At[i];
            double w1 = s->Wt[i] + dt * s->Wdt[i];
            s->Pt[i] += 0.5 * dt * (s->Vt[i] + v1);
            s->Vt[i] = v1;
            phi[i] = 0.5 * dt * (s->Wt[i] + w1);
            s->Wt[i] = w1;
        }
        rt_expso3(phi, dR);
        mm3(dR, s->Rt, Rn);
        rt_orthonormalise(Rn);
        memcpy(s->Rt, Rn, sizeof Rn);
    }
    for (i = 0; i < 3; i++) ep[i] = s->Pt[i] - d->tg[TG_P + i];
    rt_orient_err(s->Rt, d->Rd, eo);
    impedance_acceleration(d->seg, 0, x->Fe, s->Vt, d->tg + TG_V, ep, d->tg + TG_A, s->At);
    impedance_acceleration(d->seg, 3, x->Ne, s->Wt, d->wd, eo, d->wdd, s->Wdt);
}

/* Modified AHIC (Figure 5.22, Table 5-2): the target trajectory X^t (target_advance), then the error
 * reference controller  Xdd^r = Xdd^t + Kv (Xd^t - Xd) + Kp (X^t - X)   (orientation: Kp vect(R^t R^T)). */
static void ahic_modified(rt_sim *s, double dt, const task_state *x, const desired_motion *d, double *Ar, double *Or)
{
    double eo[3];
    int i;
    target_advance(s, dt, x, d);
    rt_orient_err(s->Rt, x->Rct, eo);
    for (i = 0; i < 3; i++) {
        Ar[i] = s->At[i] + s->kv[i] * (s->Vt[i] - x->V[i]) + s->kp[i] * (s->Pt[i] - x->P[i]);
        Or[i] = s->Wdt[i] + s->kv[3 + i] * (s->Wt[i] - x->w[i]) + s->kp[3 + i] * eo[i];
    }
}

/* Original AHIC (Figure 5.1): the impedance law at the measured X, Xd, sent straight to the RR (no
 * ERC); the target state follows the measurement (for the log). */
static void ahic_original(rt_sim *s, const task_state *x, const desired_motion *d, double *Ar, double *Or)
{
    double ep[3], eo[3];
    int i;
    for (i = 0; i < 3; i++) ep[i] = x->P[i] - d->tg[TG_P + i];
    rt_orient_err(x->Rct, d->Rd, eo);
    impedance_acceleration(d->seg, 0, x->Fe, x->V, d->tg + TG_V, ep, d->tg + TG_A, Ar);
    impedance_acceleration(d->seg, 3, x->Ne, x->w, d->wd, eo, d->wdd, Or);
    memcpy(s->Pt, x->P, sizeof s->Pt);
    memcpy(s->Vt, x->V, sizeof s->Vt);
    memcpy(s->At, Ar, sizeof s->At);
    memcpy(s->Rt, x->Rct, sizeof s->Rt);
}

/* RR at the acceleration level (5.2.4 with the velocity damping of 5.4.3), all in base axes:
 *   A = Jp^T Wp Jp + Jo^T Wo Jo + Wv + Wc,
 *   b = Jp^T Wp (Pdd^r - Jp_dot qd) + Jo^T Wo (wd^r - Jo_dot qd) - lambda Wv qd + Wc Zdd^t,
 * the products by the generated rr_products (A.2.2.3), a disabled subtask's weights zero; JLA as an
 * inequality task with J_c = e_i (2.4.3), the cosine buffer weight (2.4.4, ca_jla_weight, the one of the
 * velocity-level configuration control) and Zdd_i^t = -Kv qd_i - Kp (q_i - q_m) (5.2.5); the active
 * collision rows of ca_rows (level 1: J_c qdd ~ target, 3.3.15, THESIS-SPEC A.7) as further additional
 * tasks, A += w_r J_r^T J_r, b += w_r J_r^T target_r; with c2 (mode 0 with contact2's task) the second
 * contact's row J_c = n^T J_p, target Zdd^t - n^T Jdot_p qd (4.3.6b-4.3.7); qdd^t = A^-1 b by Cholesky
 * (5.2.6, 5.2.7).
 * Returns 0, -1 if A is not positive definite, -2 if ca_rows failed (message in s->ca->msg). */
static int rr_solve(const rt_sim *s, double t, const task_state *x, const double *g, const double *qm,
                    const double *qdm, const double *Ar, const double *Or, const contact_point *c2, double *qdd)
{
    double A[N * N], tmp[3], xp[3], xo[3], wpe[3], woe[3];
    int i;
    mv3(s->RC, Ar, tmp);
    for (i = 0; i < 3; i++) xp[i] = tmp[i] - x->jdot_qd[i];
    mv3(s->RC, Or, tmp);
    for (i = 0; i < 3; i++) xo[i] = tmp[i] - x->jdot_qd[3 + i];
    for (i = 0; i < 3; i++) {
        wpe[i] = g[SG_PF] > 0.5 ? s->wp[i] : 0.0;
        woe[i] = g[SG_OF] > 0.5 ? s->wo[i] : 0.0;
    }
    RT_rr_products(qm, wpe, woe, xp, xo, A, qdd);
    for (i = 0; i < N; i++) {
        A[i * N + i] += s->wv[i];
        qdd[i] -= s->lam * s->wv[i] * qdm[i];
    }
    if (s->jla)
        for (i = 0; i < N; i++) {
            double qlim, wc = ca_jla_weight(s->jl_lo[i], s->jl_hi[i], s->jl_buf, s->jl_w0, qm[i], &qlim);
            if (wc == 0.0) continue;
            A[i * N + i] += wc;
            qdd[i] += wc * (-s->jl_kv * qdm[i] - s->jl_kp * (qm[i] - qlim));
        }
    if (s->ca) {
        double Jr[CA_MAX_ROWS * N], w[CA_MAX_ROWS], z[CA_MAX_ROWS];
        int r, j, nr = ca_rows(s->ca, t, qm, qdm, 1, Jr, w, z);
        if (nr < 0) return -2;
        for (r = 0; r < nr; r++) {
            const double *Jc = Jr + r * N;
            for (i = 0; i < N; i++) {
                double wj = w[r] * Jc[i];
                qdd[i] += wj * z[r];
                for (j = 0; j < N; j++) A[i * N + j] += wj * Jc[j];
            }
        }
    }
    if (c2) {                /* the second contact's additional task (4.3.6b), one row along its normal */
        double Jc[N], z = 0.0, zd = 0.0, bias = 0.0, fe = 0.0, zdd;
        int j;
        for (j = 0; j < N; j++) Jc[j] = s->c2_n[0] * c2->J[j] + s->c2_n[1] * c2->J[N + j] + s->c2_n[2] * c2->J[2 * N + j];
        for (i = 0; i < 3; i++) {
            z += s->c2_n[i] * (c2->p[i] - s->c2_pt[i]);
            zd += s->c2_n[i] * c2->v[i];
            bias += s->c2_n[i] * c2->a[i];
            fe += s->c2_n[i] * s->F2[i];
        }
        zdd = -(s->c2_b * zd + s->c2_kz * s->c2_sel * (z - s->c2_zd) - (1.0 - s->c2_sel) * s->c2_fd + fe) / s->c2_m;
        for (i = 0; i < N; i++) {
            double wj = s->c2_w * Jc[i];
            qdd[i] += wj * (zdd - bias);
            for (j = 0; j < N; j++) A[i * N + j] += wj * Jc[j];
        }
    }
    return rt_chol_solve(A, N, qdd);
}

/* ID, the linearising inner loop: tau = InvDyn(q, qd, qdd^t, F^) (5.2.13, 5.2.14), plus the friction
 * compensation f^(qd) = fc_scale (Fc sgn(qd) + Fv qd) (5.2.15; fc_scale 1.3: the over-estimate of
 * Fig 5.18), sgn linear inside the dead band |qd| < fc_vdead. */
static void friction_compensation(const rt_sim *s, const double *qdm, double *tau)
{
    int i;
    if (s->friccomp)
        for (i = 0; i < N; i++)
            tau[i] += s->fc_scale * (s->fc_coul[i] * (fabs(qdm[i]) > s->fc_vdead ? sgn(qdm[i]) : qdm[i] / s->fc_vdead)
                                     + s->fc_visc[i] * qdm[i]);
}

static void inverse_dynamics(const rt_sim *s, const double *qm, const double *qdm, const double *qdd,
                             const double *fb, double *tau)
{
    RT_inverse_dynamics(qm, qdm, qdd, fb, tau);
    friction_compensation(s, qdm, tau);
}

/* The Slotine-Li AHIC (mode 3; 4.3.3-4.3.4, THESIS-SPEC C.4, C.5), all vectors of the task in {C} until
 * the reference goes to ca_reference in base axes:
 *   ACT X^t by target_advance (4.3.10-4.3.11, the modified AHIC's integrator and impedance law);
 *   Xd^r = Xd^t - Lambda_p (X - X^t),  Xdd^r = Xdd^t - Lambda_p (Xd - Xd^t)                     (4.3.12)
 *   w^r = w^t + Lambda_o e_o,  wd^r = wd^t + Lambda_o d/dt e_o,  e_o = vect(E), E = R^t R^T, with
 *   Edot = [w^t]x E - E [w]x (the ahic_modified orientation error; rotations and rates in {C});
 *   qd_r, qdd_r = ca_reference (2.3.19 and its derivative 4.3.4; the subtask flags of the segment zero
 *   W_P / W_O), s = qd - qd_r (4.3.13);
 *   tau = Y(q, qd, qd_r, qdd_r) a^ - K_D s + J^T F^ + f^(qd)          (4.3.14 / 4.3.16, F^ the measured
 *   wrench BY the robot, THESIS-SPEC 0.5: the sign of inverse_dynamics' external wrench);
 *   adapt: a^ += dt (-Gamma Y^T s) (4.3.19, explicit Euler at the controller rate), then a^_k clamped to
 *   [a_lo_k, a_hi_k] (the projection).
 * Returns 0, or -2 if ca_reference failed (message in s->ca->msg). */
static int slotine_li(rt_sim *s, double t, double dt, const task_state *x, const desired_motion *d,
                      const double *qm, const double *qdm, double *tau)
{
    double E[9], Ed[9], eo[3], eod[3], v[6], a[6], xr[6], ar[6], *Y = s->Y;
    int i, j, k;
    target_advance(s, dt, x, d);
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            E[3 * i + j] = s->Rt[3 * i] * x->Rct[3 * j] + s->Rt[3 * i + 1] * x->Rct[3 * j + 1] + s->Rt[3 * i + 2] * x->Rct[3 * j + 2];
    for (i = 0; i < 3; i++)                  /* Edot = [w^t]x E - E [w]x, column by column */
        for (j = 0; j < 3; j++) {
            int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            Ed[3 * i + j] = s->Wt[i1] * E[3 * i2 + j] - s->Wt[i2] * E[3 * i1 + j]
                            - (E[3 * i + j1] * x->w[j2] - E[3 * i + j2] * x->w[j1]);
        }
    eo[0] = 0.5 * (E[7] - E[5]);
    eo[1] = 0.5 * (E[2] - E[6]);
    eo[2] = 0.5 * (E[3] - E[1]);
    eod[0] = 0.5 * (Ed[7] - Ed[5]);
    eod[1] = 0.5 * (Ed[2] - Ed[6]);
    eod[2] = 0.5 * (Ed[3] - Ed[1]);
    for (i = 0; i < 3; i++) {
        v[i] = s->Vt[i] - s->lam_x[i] * (x->P[i] - s->Pt[i]);
        a[i] = s->At[i] - s->lam_x[i] * (x->V[i] - s->Vt[i]);
        v[3 + i] = s->Wt[i] + s->lam_x[3 + i] * eo[i];
        a[3 + i] = s->Wdt[i] + s->lam_x[3 + i] * eod[i];
    }
    mv3(s->RC, v, xr);
    mv3(s->RC, v + 3, xr + 3);
    mv3(s->RC, a, ar);
    mv3(s->RC, a + 3, ar + 3);
    for (i = 0; i < 3; i++) {
        s->ca->wp[i] = d->seg[SG_PF] > 0.5 ? s->wp[i] : 0.0;
        s->ca->wo[i] = d->seg[SG_OF] > 0.5 ? s->wo[i] : 0.0;
    }
    if (ca_reference(s->ca, t, qm, qdm, xr, ar, s->c_qd_r, s->c_qdd) != 0) return -2;
    for (i = 0; i < N; i++) s->c_s[i] = qdm[i] - s->c_qd_r[i];
    RT_regressor(qm, qdm, s->c_qd_r, s->c_qdd, Y);
    for (i = 0; i < N; i++) {
        double ti = -s->kd[i] * s->c_s[i];
        for (k = 0; k < RT_P; k++) ti += Y[i * RT_P + k] * s->a_hat[k];
        for (k = 0; k < 6; k++) ti += x->J[k * N + i] * x->fb[k];
        tau[i] = ti;
    }
    friction_compensation(s, qdm, tau);
    if (s->adapt && dt > 0.0)
        for (k = 0; k < RT_P; k++) {
            double g = 0.0, ak;
            for (i = 0; i < N; i++) g += Y[i * RT_P + k] * s->c_s[i];
            ak = s->a_hat[k] - dt * s->gamma[k] * g;
            s->a_hat[k] = ak < s->a_lo[k] ? s->a_lo[k] : (ak > s->a_hi[k] ? s->a_hi[k] : ak);
        }
    return 0;
}

/* The LDPD joint reference at t (mode 4): the segment of the joint task that started last (the first
 * before its start), each joint's quintic clamped to [t0, t1], so the reference rests between segments. */
static void joint_task_reference(const rt_sim *s, double t, double *q, double *qd, double *qdd)
{
    int k = 0, i;
    const double *g;
    double tau, moving;
    while (k < s->njseg - 1 && t >= s->jseg[(k + 1) * JS_WIDTH + JS_T0]) k++;
    g = s->jseg + k * JS_WIDTH;
    moving = segment_clock(g[JS_T0], g[JS_T1], t, &tau);
    for (i = 0; i < N; i++) quintic_eval(g + JS_C + 6 * i, tau, moving, q + i, qd + i, qdd + i);
}

/* LDPD, the linearised-decoupled PD of Fig 5.16 (5.4.2.2, THESIS-SPEC E.2):
 *   tau = M(q) [qdd_d + Kv (qd_d - qd) + Kp (q_d - q)] + C(q, qd) qd + G(q) + f^(qd),
 * the model part by the inverse dynamics (RNEA: M a + C qd + G in one pass) at the measured state, no
 * force term; f^ the friction compensation of inverse_dynamics. */
static void ldpd(rt_sim *s, double t, const double *qm, const double *qdm, double *tau)
{
    double qdd_d[N], zero[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int i;
    joint_task_reference(s, t, s->c_qref, s->c_qd_d, qdd_d);
    for (i = 0; i < N; i++)
        s->c_qdd[i] = qdd_d[i] + s->ld_kv[i] * (s->c_qd_d[i] - qdm[i]) + s->ld_kp[i] * (s->c_qref[i] - qm[i]);
    inverse_dynamics(s, qm, qdm, s->c_qdd, zero, tau);
}

/* The joint reference at t (mode 2): linear interpolation between the rows of the table (enum
 * rt_jref_layout, njref >= 1 rows, times increasing); before the first and after the last row its
 * angles hold, at rest. */
static void joint_reference(const rt_sim *s, double t, double *q, double *qd)
{
    const double *a = s->jref, *b;
    int lo = 0, hi = s->njref - 1, i;
    double u;
    if (hi == 0 || t < a[JR_t] || t > a[hi * JR_WIDTH + JR_t]) {
        if (t > a[JR_t]) a += hi * JR_WIDTH;
        for (i = 0; i < N; i++) {
            q[i] = a[JR_q + i];
            qd[i] = 0.0;
        }
        return;
    }
    while (hi - lo > 1) {                 /* a[lo].t <= t <= a[hi].t */
        int mid = (lo + hi) / 2;
        if (a[mid * JR_WIDTH + JR_t] <= t) lo = mid;
        else hi = mid;
    }
    b = a + hi * JR_WIDTH;
    a += lo * JR_WIDTH;
    u = (t - a[JR_t]) / (b[JR_t] - a[JR_t]);
    for (i = 0; i < N; i++) {
        q[i] = a[JR_q + i] + u * (b[JR_q + i] - a[JR_q + i]);
        qd[i] = a[JR_qd + i] + u * (b[JR_qd + i] - a[JR_qd + i]);
    }
}

/* Independent joint PID (mode 2), the controller of the collision-avoidance experiments (Sec. 3.4,
 * Appendix D: node 2 of the DSP board at 200 Hz, encoder angles, joint rates by numerical
 * differentiation). It has no model of the arm: no gravity, inertia or friction compensation.
 *   tau_i = Kp_i e_i + Ki_i I_i + Kd_i (v qd_ref,i - qdm_i),   e = q_ref - qm,   I_i += dt e_i,
 * v = pid_vref (0: the rate only damps, "the PID controller only uses the rate information ... to
 * provide damping", 3.4.4); anti-windup: I_i is clamped so that |Ki_i I_i| <= pid_imax_i. */
static void joint_pid(rt_sim *s, double t, double dt, const double *qm, const double *qdm, double *tau)
{
    double *qd_ref = s->c_qd_d;
    int i;
    joint_reference(s, t, s->c_qref, qd_ref);
    for (i = 0; i < N; i++) {
        double e = s->c_qref[i] - qm[i];
        s->pid_int[i] += dt * e;
        if (s->pid_ki[i] > 0.0) {
            double lim = s->pid_imax[i] / s->pid_ki[i];
            if (s->pid_int[i] > lim) s->pid_int[i] = lim;
            if (s->pid_int[i] < -lim) s->pid_int[i] = -lim;
        }
        tau[i] = s->pid_kp[i] * e + s->pid_ki[i] * s->pid_int[i] + s->pid_kd[i] * (s->pid_vref * qd_ref[i] - qdm[i]);
    }
}

/* One control period. t: time [s]; dt: measured period since the previous call (E.2.1; <= 0 or
 * non-finite is treated as 0, i.e. the integrators hold); qm, qdm: measured joint angles and rates;
 * wt: measured wrench [f; n] exerted by the robot on the environment, tool axes {T}.
 * Modes 0/1: the AHIC; mode 3: the Slotine-Li AHIC; mode 2: the joint PID, mode 4: LDPD (their desired
 * pose logged is that of q_ref).
 * Writes the torque command and returns 0, -1 if the RR matrix is not positive definite, or -2 if the
 * collision rows failed (rr_solve). */
int rt_ctrl_step(rt_sim *s, double t, double dt, const double *qm, const double *qdm, const double *wt, double *tau)
{
    task_state x;
    desired_motion d;
    contact_point c2;
    double Ar[3], Or[3], qdd[N];
    int rc;
    dt = measured_period(s, dt);
    measured_task_state(s, qm, qdm, wt, &x);
    if (s->c2) {
        second_contact(s, qm, qdm, &c2);
        memcpy(c2.F, s->F2, sizeof c2.F);          /* the measured force, not the model's */
    }
    if (!s->c_init) {            /* the target trajectory starts at the measured pose, at rest */
        memcpy(s->Pt, x.P, sizeof s->Pt);
        memcpy(s->Vt, x.V, sizeof s->Vt);
        memcpy(s->Wt, x.w, sizeof s->Wt);
        memset(s->At, 0, sizeof s->At);
        memset(s->Wdt, 0, sizeof s->Wdt);
        memcpy(s->Rt, x.Rct, sizeof s->Rt);
        s->c_init = 1;
        dt = 0.0;
    }
    if (s->mode == RT_JOINT_PID || s->mode == RT_LDPD) {
        double p[3], R[9], J[6 * N], a[6], zero[N] = {0}, tmp[3];
        int i;
        if (s->mode == RT_JOINT_PID) {
            joint_pid(s, t, dt, qm, qdm, tau);
            memset(s->c_qdd, 0, sizeof s->c_qdd);
        } else
            ldpd(s, t, qm, qdm, tau);
        RT_pose_jacobian_jdot(s->c_qref, zero, p, R, J, a);
        for (i = 0; i < 3; i++) tmp[i] = p[i] - s->pC[i];
        mtv3(s->RC, tmp, s->c_Pd);
        mtm3(s->RC, R, s->c_Rd);
        s->c_seg = 0;
    } else {
        tg_desired(s, t, &d);
        if (s->mode == RT_SLOTINE_LI) {
            rc = slotine_li(s, t, dt, &x, &d, qm, qdm, tau);
            if (rc != 0) return rc;
            if (s->c2) add_point_force(&c2, 1.0, tau);                 /* -J_c1^T F_z of 4.3.16 */
        } else {
            if (s->mode == RT_MODIFIED)
                ahic_modified(s, dt, &x, &d, Ar, Or);
            else
                ahic_original(s, &x, &d, Ar, Or);
            rc = rr_solve(s, t, &x, d.seg, qm, qdm, Ar, Or, s->c2 && s->c2_task ? &c2 : NULL, qdd);
            if (rc != 0) return rc;
            inverse_dynamics(s, qm, qdm, qdd, x.fb, tau);
            if (s->c2) add_point_force(&c2, 1.0, tau);                 /* -J_c1^T F_z of 4.3.9 */
            memcpy(s->c_qdd, qdd, sizeof s->c_qdd);
        }
        memcpy(s->c_qref, qm, sizeof s->c_qref);
        memcpy(s->c_qd_d, qdm, sizeof s->c_qd_d);
        memcpy(s->c_Pd, d.tg + TG_P, sizeof s->c_Pd);
        memcpy(s->c_Rd, d.Rd, sizeof s->c_Rd);
        s->c_seg = (int)d.tg[TG_SEG];
    }
    memcpy(s->c_tau, tau, sizeof s->c_tau);
    memcpy(s->c_P, x.P, sizeof s->c_P);
    memcpy(s->c_F, x.Fe, sizeof x.Fe);
    memcpy(s->c_F + 3, x.Ne, sizeof x.Ne);
    s->c_steps++;
    return 0;
}

/* ------------------------------------------------------------------ plant */

/* One penalty contact: a point at r from the tool point (base axes), depth d > 0 into a body whose
 * outward unit normal there is n, velocity v: the body pushes back k d - c (v . n) along n (never
 * pulling) and Coulomb friction mu f_n against the sliding velocity (regularised by v_reg); the
 * wrench the robot exerts (the opposite) about the tool point is added to Fb. */
static void point_contact(double d, const double *n, const double *r, const double *v, double k, double c,
                          double mu, double v_reg, double *Fb)
{
    double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2], fn = k * d - c * vn, vt[3], vt2 = 0.0, g, f[3];
    int i;
    if (!(fn > 0.0)) return;
    for (i = 0; i < 3; i++) {
        vt[i] = v[i] - vn * n[i];
        vt2 += vt[i] * vt[i];
    }
    g = mu * fn / sqrt(vt2 + v_reg * v_reg);
    for (i = 0; i < 3; i++) {
        f[i] = -(fn * n[i] - g * vt[i]);
        Fb[i] += f[i];
    }
    Fb[3] += r[1] * f[2] - r[2] * f[1];                               /* r x f */
    Fb[4] += r[2] * f[0] - r[0] * f[2];
    Fb[5] += r[0] * f[1] - r[1] * f[0];
}

/* The closest point to (r, z) on the segment a-b of the hole's profile (radius, height); returns the
 * squared distance. */
static double profile_closest(double r, double z, const double *a, const double *b, double *c)
{
    double ex = b[0] - a[0], ez = b[1] - a[1], u = ((r - a[0]) * ex + (z - a[1]) * ez) / (ex * ex + ez * ez);
    if (u < 0.0) u = 0.0;
    if (u > 1.0) u = 1.0;
    c[0] = a[0] + u * ex;
    c[1] = a[1] + u * ez;
    return (r - c[0]) * (r - c[0]) + (z - c[1]) * (z - c[1]);
}

/* Depth of the point qh ({H} axes) in the hole block's material near hole j (0 outside it) and the
 * outward normal nh there: the material is z < 0 outside the hole's void, a 45 deg chamfer from radius
 * rc at the top to ph_rh at depth rc - ph_rh, the bore to ph_depth; the exit is the nearest point of the
 * profile (the top surface beyond rc, the chamfer, the bore, the hole's bottom). */
static double hole_depth(const rt_sim *s, int j, const double *qh, double *nh)
{
    double dx = qh[0] - s->ph_xy[2 * j], dy = qh[1] - s->ph_xy[2 * j + 1], r = sqrt(dx * dx + dy * dy), z = qh[2];
    double rc = s->ph_rc[j], rh = s->ph_rh, w = rc - rh, ux = 1.0, uy = 0.0, void_r, best = HUGE_VAL, c[2], nr = 0.0, nz = 1.0;
    const double P[5][2] = {{rc + 1.0, 0.0}, {rc, 0.0}, {rh, -w}, {rh, -s->ph_depth}, {0.0, -s->ph_depth}};
    int k;
    nh[0] = nh[1] = 0.0;
    nh[2] = 1.0;
    if (!(z < 0.0)) return 0.0;
    void_r = z >= -w ? rh + (z + w) : (z >= -s->ph_depth ? rh : -1.0);
    if (r < void_r) return 0.0;
    if (r > 0.0) {
        ux = dx / r;
        uy = dy / r;
    }
    for (k = 0; k < 4; k++) {
        double d2 = profile_closest(r, z, P[k], P[k + 1], c);
        if (d2 < best) {
            double d = sqrt(d2);
            best = d2;
            if (d > 0.0) {
                nr = (c[0] - r) / d;
                nz = (c[1] - z) / d;
            } else {                                  /* on the face: its normal, into the void */
                double ex = P[k + 1][0] - P[k][0], ez = P[k + 1][1] - P[k][1], e = sqrt(ex * ex + ez * ez);
                nr = ez / e;
                nz = -ex / e;
            }
        }
    }
    nh[0] = nr * ux;
    nh[1] = nr * uy;
    nh[2] = nz;
    return sqrt(best);
}

/* The nearest hole to the point qh ({H} axes) in the block's plane. */
static int nearest_hole(const rt_sim *s, const double *qh)
{
    int j, best = 0;
    double dmin = HUGE_VAL;
    for (j = 0; j < s->ph_nh; j++) {
        double dx = qh[0] - s->ph_xy[2 * j], dy = qh[1] - s->ph_xy[2 * j + 1];
        if (dx * dx + dy * dy < dmin) {
            dmin = dx * dx + dy * dy;
            best = j;
        }
    }
    return best;
}

/* The depth (and base-axes normal n) of the point at r from the tool point p in the block, 0 outside. */
static double block_depth(const rt_sim *s, const double *p, const double *r, double *n)
{
    double q[3], qh[3], nh[3], d;
    int i;
    for (i = 0; i < 3; i++) q[i] = p[i] + r[i] - s->ph_o[i];
    mtv3(s->ph_R, q, qh);
    d = hole_depth(s, nearest_hole(s, qh), qh, nh);
    mv3(s->ph_R, nh, n);
    return d;
}

/* The peg's contacts with the block: at each station along the peg (the tip, the cone's middle and end,
 * then every PEG_STEP_M of the shank to the flange) one contact, the deeper of the ring's point
 * farthest from the nearest hole's axis and its lowest point (along -z_H); the flange's rim at
 * PEG_RIM points. R: the tool's orientation (peg axis = tool x, the body at -x from the tip p). */
enum { PEG_RIM = 8 };
#define PEG_STEP_M 0.005

static void peg_wrench(const rt_sim *s, const double *p, const double *R, const double *v, const double *w,
                       double *Fb)
{
    const double ax[3] = {R[0], R[3], R[6]}, ey[3] = {R[1], R[4], R[7]}, ez[3] = {R[2], R[5], R[8]};
    double zH[3] = {s->ph_R[2], s->ph_R[5], s->ph_R[8]};
    int nsh = (int)ceil((s->ph_len - s->ph_cone) / PEG_STEP_M - 1e-9), nst = 3 + (nsh > 0 ? nsh : 0), k, i;
    for (k = 0; k < nst + PEG_RIM; k++) {
        double sk, rho, c[3], cand[2][3], n[3], nbest[3], r[3], d, dbest = 0.0, vk[3];
        int m, best = -1;
        if (k < nst) {
            if (k < 3) {
                sk = 0.5 * k * s->ph_cone;
                rho = s->ph_tip + 0.5 * k * (s->ph_rp - s->ph_tip);
            } else {
                sk = s->ph_cone + (k - 2) * (s->ph_len - s->ph_cone) / nsh;
                rho = s->ph_rp;
            }
            for (i = 0; i < 3; i++) c[i] = -sk * ax[i];
            {   /* the ring's extreme points: toward the nearest hole's wall, and down */
                double q[3], qh[3], u[3], dirs[2][3];
                int j;
                for (i = 0; i < 3; i++) q[i] = p[i] + c[i] - s->ph_o[i];
                mtv3(s->ph_R, q, qh);
                j = nearest_hole(s, qh);
                u[0] = qh[0] - s->ph_xy[2 * j];
                u[1] = qh[1] - s->ph_xy[2 * j + 1];
                u[2] = 0.0;
                if (u[0] * u[0] + u[1] * u[1] == 0.0) u[0] = 1.0;
                mv3(s->ph_R, u, dirs[0]);
                for (i = 0; i < 3; i++) dirs[1][i] = -zH[i];
                for (m = 0; m < 2; m++) {
                    double a = dirs[m][0] * ax[0] + dirs[m][1] * ax[1] + dirs[m][2] * ax[2], nn = 0.0;
                    for (i = 0; i < 3; i++) {          /* the direction's part in the ring's plane */
                        cand[m][i] = dirs[m][i] - a * ax[i];
                        nn += cand[m][i] * cand[m][i];
                    }
                    nn = nn > 0.0 ? rho / sqrt(nn) : 0.0;
                    for (i = 0; i < 3; i++) cand[m][i] = c[i] + nn * cand[m][i];
                }
            }
        } else {                                       /* the flange's rim */
            double th = 2.0 * RT_PI * (k - nst) / PEG_RIM;
            for (i = 0; i < 3; i++) cand[0][i] = -s->ph_len * ax[i] + s->ph_rf * (cos(th) * ey[i] + sin(th) * ez[i]);
            memcpy(cand[1], cand[0], sizeof cand[0]);
        }
        for (m = 0; m < 2; m++) {
            d = block_depth(s, p, cand[m], n);
            if (d > dbest) {
                dbest = d;
                best = m;
                memcpy(nbest, n, sizeof n);
            }
        }
        if (best < 0) continue;
        memcpy(r, cand[best], sizeof r);
        vk[0] = v[0] + w[1] * r[2] - w[2] * r[1];                     /* v + w x r */
        vk[1] = v[1] + w[2] * r[0] - w[0] * r[2];
        vk[2] = v[2] + w[0] * r[1] - w[1] * r[0];
        point_contact(dbest, nbest, r, vk, s->ph_k, s->ph_c, s->ph_mu, s->ph_vreg, Fb);
    }
}

/* Environment wrench exerted by the robot ON the environment about the tool point, base axes: the
 * plane spring/damper (no adhesion) with regularised Coulomb friction at each of the tool's contact
 * points (cp_n points cp[3 i..3 i+2] in tool axes; the tool point itself when cp_n is 0), summed with
 * their moments about the tool point (H6-5's rigid plate: its corners); the peg in the hole block
 * (peg_wrench); a prescribed force on the tool. p, R, v, w: tool position, orientation, linear and
 * angular velocity. */
void rt_contact_wrench(const rt_sim *s, double t, const double *p, const double *R, const double *v,
                       const double *w, double *Fb)
{
    int i, k, np = s->cp_n > 0 ? s->cp_n : 1;
    for (i = 0; i < 6; i++) Fb[i] = 0.0;
    if (s->surface)
        for (k = 0; k < np; k++) {
            double r[3] = {0.0, 0.0, 0.0}, vk[3], d = 0.0;
            if (s->cp_n > 0) mv3(R, s->cp + 3 * k, r);
            vk[0] = v[0] + w[1] * r[2] - w[2] * r[1];                 /* v + w x r */
            vk[1] = v[1] + w[2] * r[0] - w[0] * r[2];
            vk[2] = v[2] + w[0] * r[1] - w[1] * r[0];
            for (i = 0; i < 3; i++) d -= (p[i] + r[i] - s->s_pt[i]) * s->s_n[i];
            if (d > 0.0) point_contact(d, s->s_n, r, vk, s->s_k, s->s_c, s->s_mu, s->s_vreg, Fb);
        }
    if (s->ph) peg_wrench(s, p, R, v, w, Fb);
    if (t >= s->x_t0 && t < s->x_t1)
        for (i = 0; i < 3; i++) Fb[i] -= s->x_f[i];
}

/* Tool pose, velocity and the environment wrench at (t, q, qd); R returned for the sensor. */
static void tool_state(const rt_sim *s, double t, const double *q, const double *qd, double *p, double *R,
                       double *J, double *Fb)
{
    double a[6], v[6];
    int i, j;
    RT_pose_jacobian_jdot(q, qd, p, R, J, a);
    for (i = 0; i < 6; i++) {
        v[i] = 0.0;
        for (j = 0; j < N; j++) v[i] += J[i * N + j] * qd[j];
    }
    rt_contact_wrench(s, t, p, R, v, v + 3, Fb);
}

/* Solve M qdd = rhs for the joints not stuck (qdd = 0 on stuck joints). Returns holding friction
 * f_S = M_SF qdd_F - rhs_S on stuck joints in fh (friction torque needed to keep them at rest). */
static int solve_free(const double *M, const double *rhs, const int *stuck, double *qdd, double *fh)
{
    double Mf[N * N], bf[N];
    int idx[N], m = 0, i, j;
    for (i = 0; i < N; i++)
        if (!stuck[i]) idx[m++] = i;
    for (i = 0; i < m; i++) {
        bf[i] = rhs[idx[i]];
        for (j = 0; j < m; j++) Mf[i * m + j] = M[idx[i] * N + idx[j]];
    }
    if (m > 0 && rt_chol_solve(Mf, m, bf) != 0) return -1;
    for (i = 0; i < N; i++) qdd[i] = 0.0;
    for (i = 0; i < m; i++) qdd[idx[i]] = bf[i];
    for (i = 0; i < N; i++) {
        fh[i] = 0.0;
        if (stuck[i]) {
            double f = -rhs[i];
            for (j = 0; j < N; j++) f += M[i * N + j] * qdd[j];
            fh[i] = f;
        }
    }
    return 0;
}

/* Joint accelerations of the rigid arm with rotor inertia (M includes armature):
 * M qdd = tau - C qd - G - J^T F + f_friction (5.2.12). Friction (Table B-5): while sliding
 * f = -sgn(qd) (Fc + (Fs - Fc) exp(-(qd/v_s)^2)) - Fv qd (Stribeck curve between the stiction Fs and
 * the Coulomb level Fc); a joint at rest (|qd| < v_eps) stays stuck while the torque needed to hold it
 * is below its breakaway torque Fs = f_brk (Karnopp-type stick-slip, resolved jointly for all joints).
 * determine = 1 re-evaluates the stick/slip mode (start of an RK4 step) and zeroes qd of stuck joints. */
void rt_plant_accel(rt_sim *s, double t, const double *q, double *qd, const double *tau, int determine, double *qdd)
{
    double p[3], R[9], J[6 * N], Fb[6], h[N], M[N * N], rhs[N], fh[N];
    int i, it;
    if (s->kinematic) {
        for (i = 0; i < N; i++) qdd[i] = s->qdd_cmd[i];
        return;
    }
    if (determine && s->friction)
        for (i = 0; i < N; i++) {
            if (fabs(qd[i]) < s->v_eps) {
                s->stuck[i] = 1;
                qd[i] = 0.0;
            } else {
                s->stuck[i] = 0;
                s->dir[i] = sgn(qd[i]);
            }
        }
    if (!s->friction)
        for (i = 0; i < N; i++) s->stuck[i] = 0;
    tool_state(s, t, q, qd, p, R, J, Fb);
    RT_bias_forces(q, qd, Fb, h);
    RT_mass_matrix(q, M);
    if (s->c2) {
        contact_point c;
        second_contact(s, q, qd, &c);
        add_point_force(&c, 1.0, h);
    }
    for (i = 0; i < N; i++) {
        rhs[i] = tau[i] - h[i];
        if (s->friction && !s->stuck[i]) {
            double u = qd[i] / s->v_s;
            rhs[i] -= s->dir[i] * (s->f_coul[i] + (s->f_brk[i] - s->f_coul[i]) * exp(-u * u)) + s->f_visc[i] * qd[i];
        }
    }
    for (it = 0; it <= N; it++) {
        int worst = -1;
        double wr = 1.0;
        if (solve_free(M, rhs, s->stuck, qdd, fh) != 0) {
            set_fault(s, 10, t, "mass matrix M(q) is not positive definite (joint accelerations undefined)");
            for (i = 0; i < N; i++) qdd[i] = NAN;
            return;
        }
        if (!determine || !s->friction) break;
        for (i = 0; i < N; i++)
            if (s->stuck[i] && fabs(fh[i]) > wr * s->f_brk[i]) {
                wr = fabs(fh[i]) / (s->f_brk[i] > 0.0 ? s->f_brk[i] : RT_ZERO_BREAKAWAY_NM);
                worst = i;
            }
        if (worst < 0) break;
        /* breakaway: the joint slides in the direction of the torque it can no longer hold */
        s->stuck[worst] = 0;
        s->dir[worst] = -sgn(fh[worst]);
        rhs[worst] -= s->f_brk[worst] * s->dir[worst];      /* Stribeck curve at zero rate */
    }
}

/* One RK4 step of length dt with the stick/slip mode frozen over the step; a sliding joint whose
 * velocity reverses within the step is stopped (friction cannot reverse motion). Returns 0, or -1
 * (a fault naming the first non-finite acceleration, angle or rate; the state is left at the start
 * of the step). */
static int rk4_step(rt_sim *s, double dt)
{
    double q0[N], q1[N], v1[N], v[4][N], k[4][N], qn[N], vn[N];
    int i, j;
    if (s->kinematic) {      /* exact double integration of the held qdd^t */
        for (i = 0; i < N; i++) {
            qn[i] = s->q[i] + dt * (s->qd[i] + 0.5 * dt * s->qdd_cmd[i]);
            vn[i] = s->qd[i] + dt * s->qdd_cmd[i];
        }
    } else {
        const double c[4] = {0.0, 0.5, 0.5, 1.0};             /* stage times, fractions of dt */
        memcpy(q0, s->q, sizeof q0);
        rt_plant_accel(s, s->t, q0, s->qd, s->tau_app, 1, k[0]);
        if (check_joints(s, s->t, k[0], "acceleration qdd")) return -1;
        memcpy(v[0], s->qd, sizeof v[0]);
        for (j = 1; j < 4; j++) {
            for (i = 0; i < N; i++) {
                q1[i] = q0[i] + c[j] * dt * v[j - 1][i];
                v[j][i] = v[0][i] + c[j] * dt * k[j - 1][i];
            }
            memcpy(v1, v[j], sizeof v1);
            rt_plant_accel(s, s->t + c[j] * dt, q1, v1, s->tau_app, 0, k[j]);
            if (check_joints(s, s->t + c[j] * dt, k[j], "acceleration qdd")) return -1;
        }
        for (i = 0; i < N; i++) {
            qn[i] = q0[i] + dt / 6.0 * (v[0][i] + 2.0 * v[1][i] + 2.0 * v[2][i] + v[3][i]);
            vn[i] = v[0][i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
            if (s->friction && !s->stuck[i] && vn[i] * s->dir[i] < 0.0) vn[i] = 0.0;
        }
    }
    if (check_joints(s, s->t + dt, qn, "angle q") || check_joints(s, s->t + dt, vn, "rate qd")) return -1;
    memcpy(s->q, qn, sizeof qn);
    memcpy(s->qd, vn, sizeof vn);
    s->t += dt;
    return 0;
}

/* ------------------------------------------------------------------ JR3 sensor */

/* Advance the sensor's 8 kHz sampler and its cascade of first-order low-pass filters (cutoffs
 * 500, 125, 31.25, 7.81 Hz, 6.3.3) to time t; the true wrench is interpolated linearly between
 * the previous call and now, plus, with fs_noise_raw, the uniform noise on each 8 kHz sample (the
 * strain gauges' noise, which the cascade filters: H6-4). F: wrench robot -> environment in tool axes. */
static void sensor_advance(rt_sim *s, double t, const double *F)
{
    long j;
    int c, k;
    double span = t - s->fs_tlast;
    for (j = s->fs_tick + 1; (double)j / s->fs_rate <= t + 1e-12; j++) {
        double tj = (double)j / s->fs_rate, u = span > 0.0 ? (tj - s->fs_tlast) / span : 1.0;
        if (u > 1.0) u = 1.0;
        if (u < 0.0) u = 0.0;
        for (c = 0; c < 6; c++) {
            s->fs_y[0][c] = s->fs_Flast[c] + u * (F[c] - s->fs_Flast[c]);
            if (s->fs_noise_raw && s->fs_noise[c] > 0.0) s->fs_y[0][c] += s->fs_noise[c] * urand(&s->rng);
            for (k = 0; k < 4; k++) s->fs_y[k + 1][c] += s->fs_alpha[k] * (s->fs_y[k][c] - s->fs_y[k + 1][c]);
        }
        s->fs_tick = j;
    }
    memcpy(s->fs_Flast, F, sizeof s->fs_Flast);
    s->fs_tlast = t;
}

/* Sensor output: selected filter stage + uniform noise (without fs_noise_raw), ADC quantisation, range limits (Table B-6).
 * Returns 1 on overload (reading clipped), 0 otherwise. */
static int sensor_read(rt_sim *s, double t, double *out)
{
    int c, over = 0;
    for (c = 0; c < 6; c++) {
        double v = s->fs_y[s->fs_stage][c];
        if (!s->fs_noise_raw && s->fs_noise[c] > 0.0) v += s->fs_noise[c] * urand(&s->rng);
        if (s->fs_bits > 0) {
            double lsb = s->fs_range[c] / ldexp(1.0, s->fs_bits - 1);
            v = lsb * floor(v / lsb + 0.5);
        }
        if (v > s->fs_range[c]) {
            v = s->fs_range[c];
            over = 1;
        } else if (v < -s->fs_range[c]) {
            v = -s->fs_range[c];
            over = 1;
        }
        out[c] = v;
    }
    if (t >= s->fs_nan_at) out[2] = NAN;   /* fault injection (tests) */
    return over;
}

/* ------------------------------------------------------------------ actuators, encoders */

/* Torque command -> current command -> 12-bit DAC -> current amplifier -> saturated motor torque. */
void rt_actuate(const rt_sim *s, const double *tau_cmd, double *tau)
{
    int i;
    for (i = 0; i < N; i++) {
        double cur;
        if (!s->actuators) {
            tau[i] = tau_cmd[i];
            continue;
        }
        cur = tau_cmd[i] / s->kt[i];
        if (s->dac_bits > 0) {
            double lsb = 2.0 * s->dac_vmax / ldexp(1.0, s->dac_bits), code;
            double hi = ldexp(1.0, s->dac_bits - 1) - 1.0, lo = -ldexp(1.0, s->dac_bits - 1);
            code = floor(cur / s->amp_gain / lsb + 0.5);
            if (code > hi) code = hi;
            if (code < lo) code = lo;
            cur = code * lsb * s->amp_gain;
        }
        if (cur > s->imax[i]) cur = s->imax[i];
        if (cur < -s->imax[i]) cur = -s->imax[i];
        tau[i] = cur * s->kt[i];
    }
}

/* Encoder angles: q rounded down to whole counts (counts_per_rad = resolution x 4 (quadrature) x
 * gear ratio / 2 pi); with the encoders off, or for a joint without counts (cpr 0), q itself. */
void rt_encode(const rt_sim *s, const double *q, double *qm)
{
    int i;
    for (i = 0; i < N; i++) qm[i] = s->encoders && s->cpr[i] > 0.0 ? floor(q[i] * s->cpr[i]) / s->cpr[i] : q[i];
}

/* Measurements at time t: encoder angles (rt_encode), joint rates by backward differences of the
 * quantised angles over the measured period (the true rates with the encoders off), and the JR3
 * wrench (tool axes). */
void rt_measure(rt_sim *s, double t, double *qm, double *qdm, double *wt)
{
    double p[3], R[9], J[6 * N], Fb[6], Ft[6];
    int i, over;
    double dt = t - s->tm_prev;
    rt_encode(s, s->q, qm);
    for (i = 0; i < N; i++) {
        if (s->encoders)
            qdm[i] = dt > 0.0 ? (qm[i] - s->qm_prev[i]) / dt : s->qdm_prev[i];
        else
            qdm[i] = s->qd[i];
        s->qm_prev[i] = qm[i];
        s->qdm_prev[i] = qdm[i];
    }
    if (dt > 0.0) s->tm_prev = t;
    tool_state(s, t, s->q, s->qd, p, R, J, Fb);
    memcpy(s->Fb, Fb, sizeof Fb);
    if (s->c2) {             /* the second contact's force, measured exactly (no sensor model given) */
        contact_point c;
        second_contact(s, s->q, s->qd, &c);
        memcpy(s->F2, c.F, sizeof s->F2);
    }
    mtv3(R, Fb, Ft);
    mtv3(R, Fb + 3, Ft + 3);
    sensor_advance(s, t, Ft);
    over = sensor_read(s, t, wt);
    if (over && s->fs_overload_fault)
        set_fault(s, 3, t, "force/torque sensor overload (reading beyond the JR3 range of Table B-6)");
}

/* Integrate the plant to t1 with RK4 steps of at most h_max, the torque held (zero-order hold).
 * Returns 0, or -1 with a fault: more than RT_MAX_SUBSTEPS steps (h_max too small for the span, or
 * not a positive number), or a non-finite state (the plant stays at the last finite one, at s->t). */
int rt_plant_advance(rt_sim *s, double t1)
{
    double span = t1 - s->t, h, steps, p[3], R[9], J[6 * N], Fb[6], Ft[6];
    long n, i;
    if (!(span > 0.0)) return 0;
    steps = ceil(span / s->h_max - 1e-9);
    if (!(steps <= (double)RT_MAX_SUBSTEPS)) {
        char b[160];
        snprintf(b, sizeof b, "the plant needs %g RK4 steps of at most %g s to reach the next controller instant "
                 "(limit %d)", steps, s->h_max, RT_MAX_SUBSTEPS);
        set_fault(s, 9, s->t, b);
        return -1;
    }
    n = steps < 1.0 ? 1 : (long)steps;
    h = span / (double)n;
    for (i = 0; i < n; i++) {
        if (i > 0) {         /* feed the sensor at every plant step */
            tool_state(s, s->t, s->q, s->qd, p, R, J, Fb);
            mtv3(R, Fb, Ft);
            mtv3(R, Fb + 3, Ft + 3);
            sensor_advance(s, s->t, Ft);
        }
        if (rk4_step(s, h)) return -1;
    }
    s->t = t1;
    return 0;
}

/* ------------------------------------------------------------------ the mixed-rate loop (5.4.1) */

/* Run the controller at the instants tk[0..nk-1] (the plant integrated continuously in between) and
 * write one log row per instant. Returns the number of rows written; on a fault the arm is braked
 * (joint rates zeroed, zero torque), s->fault/s->msg are set and the loop stops. */
long rt_run(rt_sim *s, const double *tk, long nk, double *log)
{
    double qm[N], qdm[N], wt[6], tau[N], Fc[3], tmp[3], P[3], eo[3], p[3], R[9], J[6 * N], Fb[6], Rct[9];
    const char *const wrench[6] = {"fx", "fy", "fz", "nx", "ny", "nz"};
    long k;
    int i, nst;
    for (k = 0; k < nk; k++) {
        double t = tk[k], *row = log + k * LG_WIDTH;
        int rc = 0;
        rt_plant_advance(s, t);
        rt_measure(s, t, qm, qdm, wt);
        if (!s->fault)
            for (i = 0; i < 6; i++)
                if (!rt_finite(wt[i])) {
                    char b[80];
                    snprintf(b, sizeof b, "force/torque sensor reading %s is %s", wrench[i], nonfinite_name(wt[i]));
                    set_fault(s, 4, t, b);
                    break;
                }
        if (!s->fault)
            for (i = 0; i < N; i++)
                if (s->q[i] < s->q_lo[i] || s->q[i] > s->q_hi[i]) {
                    char b[80];
                    snprintf(b, sizeof b, "joint %d reached its hard limit (q = %.2f deg)", i + 1, s->q[i] * 180.0 / RT_PI);
                    set_fault(s, 6, t, b);
                    break;
                }
        if (!s->fault) {
            rc = rt_ctrl_step(s, t, k > 0 ? t - tk[k - 1] : 0.0, qm, qdm, wt, tau);
            if (rc == -2) {
                char b[sizeof s->msg];
                snprintf(b, sizeof b, "collision avoidance: %.200s", s->ca->msg);
                set_fault(s, 11, t, b);
            } else if (rc != 0)
                set_fault(s, 7, t, "redundancy-resolution matrix not positive definite");
            else
                for (i = 0; i < N; i++)
                    if (!rt_finite(tau[i])) {
                        char b[80];
                        snprintf(b, sizeof b, "controller torque command of joint %d is %s", i + 1, nonfinite_name(tau[i]));
                        set_fault(s, 8, t, b);
                        break;
                    }
        }
        memcpy(s->qdd_cmd, s->c_qdd, sizeof s->qdd_cmd);
        if (s->fault) {
            for (i = 0; i < N; i++) {
                tau[i] = 0.0;
                s->qd[i] = 0.0;     /* brakes on */
                s->qdd_cmd[i] = 0.0;
            }
        }
        rt_actuate(s, tau, s->tau_app);
        /* log */
        tool_state(s, t, s->q, s->qd, p, R, J, Fb);
        for (i = 0; i < 3; i++) tmp[i] = p[i] - s->pC[i];
        mtv3(s->RC, tmp, P);
        mtv3(s->RC, s->Fb, Fc);
        mtm3(s->RC, R, Rct);
        rt_orient_err(Rct, s->c_Rd, eo);
        nst = 0;
        for (i = 0; i < N; i++) nst += s->stuck[i];
        row[LG_t] = t;
        row[LG_seg] = s->c_seg;
        row[LG_nstuck] = nst;
        row[LG_gap_min] = s->ca ? s->ca->gap_min : NAN;
        row[LG_pair_min] = s->ca ? s->ca->pair_min : -1;
        row[LG_n_active] = s->ca ? s->ca->n_active : 0;
        for (i = 0; i < N; i++) {
            row[LG_q + i] = s->q[i];
            row[LG_qd + i] = s->qd[i];
            row[LG_qm + i] = qm[i];
            row[LG_qdm + i] = qdm[i];
            row[LG_tau_cmd + i] = tau[i];
            row[LG_tau + i] = s->tau_app[i];
            row[LG_qdd_t + i] = s->c_qdd[i];
            row[LG_q_ref + i] = s->c_qref[i];
            row[LG_qd_r + i] = s->c_qd_r[i];
            row[LG_s + i] = s->c_s[i];
            row[LG_q_d + i] = s->c_qref[i];
            row[LG_qd_d + i] = s->c_qd_d[i];
        }
        for (i = 0; i < RT_P; i++) row[LG_a_hat + i] = s->mode == RT_SLOTINE_LI ? s->a_hat[i] : 0.0;
        for (i = 0; i < 3; i++) {
            row[LG_P + i] = P[i];
            row[LG_Pd + i] = s->c_Pd[i];
            row[LG_Pt + i] = s->Pt[i];
            row[LG_eo + i] = eo[i];
            row[LG_F + i] = Fc[i];
            row[LG_F2 + i] = s->c2 ? s->F2[i] : 0.0;
            row[LG_Fm + i] = s->c_F[i];
            row[LG_Nm + i] = s->c_F[3 + i];
        }
        mtv3(s->RC, s->Fb + 3, row + LG_N);
        if (s->fault) return k + 1;
    }
    return nk;
}

/* Benchmark: time rt_ctrl_step on n recorded inputs (rows of enum rt_replay_layout); us[i] receives
 * each call's wall time in microseconds. Returns the total. */
double rt_time_ctrl(rt_sim *s, const double *rows, long n, double *us)
{
    struct timespec a, b;
    double tau[N], tot = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        const double *r = rows + i * RP_WIDTH;
        clock_gettime(CLOCK_MONOTONIC, &a);
        rt_ctrl_step(s, r[RP_t], r[RP_dt], r + RP_qm, r + RP_qdm, r + RP_wt, tau);
        clock_gettime(CLOCK_MONOTONIC, &b);
        us[i] = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
        tot += us[i];
    }
    return tot;
}
