/* ca.c -- configuration control: collision avoidance (thesis Chapter 3, THESIS-SPEC §A.1-A.7), the
 * optimisation and joint-combination additional tasks (Chapter 2, §B.3, §B.6; S4-7), and the
 * self-motion-stabilised reference of Chapter 4 (§C.1, §C.4).
 *
 * Interface and layouts: ca.h. Python builds the ca_sim (runtime/avoidance.py: the robot's collision
 * model, Settings, obstacles) and has a readable reference of every step below
 * (ConfigurationControl.reference_rows / reference_task_rows / reference_step); tests/test_avoidance.py
 * and tests/test_task_rows.py check both against finite differences, numpy's SVD and least squares.
 * One step, top to bottom:
 *   frames      place_frames: RT_link_frames (velocity level) or RT_link_kinematics (acceleration
 *               level: velocities and J-dot q-dot of material points), 3.3.1-3.3.2
 *   primitives  world_shape, axis_frame: every arm primitive placed in the base frame, obstacles
 *               moved by obstacle_motion
 *   pairs       collision_rows: every arm primitive x every obstacle and every self pair; cheap lower
 *               bounds first (pair_bound: bounding spheres, separating axes, capsule hulls),
 *               geo_closest (geometry.c, exact) only where it can matter
 *   rows        add_row: J_c = -u^T (J^c_a(p_a) - J^c_b(p_b)) (3.3.13-3.3.15), W_c (3.3.16), targets
 *   tasks       task_rows: the optimisation row Z = N_e^T dpsi/dq (opt_row, 2.3.26-2.3.28: J_c and
 *               Jdot_c analytic from the tool Jacobian's derivatives, dP / dz) and Z = c^T q
 *   solve       ca_vel_step: (3.3.7-3.3.11) + JLA (2.4.4) + W_v (§A.3), Cholesky (rt_chol_solve)
 *   loop        ca_run: Euler q += dt qdot, one log row per step
 *   reference   ca_reference: qd_r (2.3.19) and its time derivative qdd_r (4.3.4) for rt.c's
 *               Slotine-Li controller; ca_point_kinematics for its second contact point
 *
 * Near-parallel axes (§A.6, Fig 3.5): as two axes turn through parallel, the critical point of two
 * overlapping flat cylinders jumps from one end of their overlap to the other (geo_closest's distance
 * is exact and its capsule answer is blended, but a rim contact found by GJK is not), so one row per
 * pair would make A(q) and b(q) jump. The thesis' remedy, two rows, is kept and made continuous:
 * for two primitives with axes, beta(sin nu) = 1 for sin nu <= CA_PAR_SIN0, 0 for sin nu >= CA_PAR_SIN1
 * (the thesis reading's 0.1 [R]), a cosine between; the pair's row has weight (1 - beta) W_c and four
 * end rows (each axis end of one to its clamped projection on the other's axis: the thesis' B_i, T_i
 * and, Q-22, B_j, T_j) weight beta W_c / 2 each; W_c and the repulsion use the pair's gap. The end
 * rows are continuous (clamped projections), the pair's row has weight 0 where it jumps.
 * tests/test_avoidance.py sweeps a link through parallel with a cylinder obstacle.
 *
 * C99, no allocation, no globals. Units m, rad, s; every vector in base axes.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <string.h>
#include <stdio.h>
#include <time.h>
#include "rt_cfg.h"
#include "rt_api.h"
#include "ca.h"

#define N RT_N
#define NF (N + 1)              /* frames of link_frames: 1..n, then the tool */
#define CA_PI 3.14159265358979323846
#define CA_FAR 1e300            /* "no pair": the minimum over an empty set */
#define CA_MIN_CORE 1e-9        /* m: core distance below which the curvature term of the bias is dropped */
#define CA_PAR_SIN0 0.05        /* sin nu at or below which a pair's rows are its end rows only */
#define CA_PAR_SIN1 0.1         /* sin nu at or above which a pair has its one row only */

/* ca.h's array sizes are literals for cffi; they must be the enum ca_limits (a compile-time check). */
typedef char ca_sizes_match[(sizeof(((ca_sim *)0)->prim) == CA_MAX_PRIMS * sizeof(ca_prim)
                             && sizeof(((ca_sim *)0)->obs) == CA_MAX_OBS * sizeof(ca_obstacle)
                             && sizeof(((ca_sim *)0)->self_a) == CA_MAX_SELF * sizeof(int)
                             && sizeof(((ca_sim *)0)->gap) == CA_MAX_PAIRS * sizeof(double)
                             && sizeof(((ca_sim *)0)->gap_obs) == CA_MAX_OBS * sizeof(double)
                             && sizeof(((ca_obstacle *)0)->kt) == CA_MAX_KNOTS * sizeof(double)
                             && CL_WIDTH - CL_gap_obs == CA_MAX_OBS
                             && CA_MAX_PAIRS >= CA_MAX_PRIMS * CA_MAX_OBS + CA_MAX_SELF) ? 1 : -1];

/* ------------------------------------------------------------------ 3-vectors */
static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void frame_point(const double *o, const double *R, const double *r, double *p)   /* p = o + R r */
{
    int i;
    for (i = 0; i < 3; i++) p[i] = o[i] + R[3 * i] * r[0] + R[3 * i + 1] * r[1] + R[3 * i + 2] * r[2];
}

/* ------------------------------------------------------------------ frames and primitives */
typedef struct frames {
    double o[NF * 3], R[NF * 9];            /* origins, rotations (row-major) of frames 1..n, tool */
    double w[NF * 3], v[NF * 3], wd[NF * 3], a[NF * 3];   /* rates, accelerations at qdd = 0 */
    int moving;                              /* 1: w, v, wd, a filled */
} frames;

static void place_frames(const double *q, const double *qd, frames *f)
{
    f->moving = qd != NULL;
    if (qd)
        RT_link_kinematics(q, qd, f->o, f->R, f->w, f->v, f->wd, f->a);
    else
        RT_link_frames(q, f->o, f->R);
}

/* An arm primitive in the base frame: body 0 is the base, body b >= 1 frame b-1 of link_frames. */
static void world_shape(const frames *f, const ca_prim *p, geo_shape *g)
{
    g->kind = p->kind;
    g->r = p->r;
    if (p->body == 0) {
        memcpy(g->p0, p->p0, sizeof g->p0);
        memcpy(g->p1, p->p1, sizeof g->p1);
    } else {
        frame_point(f->o + 3 * (p->body - 1), f->R + 9 * (p->body - 1), p->p0, g->p0);
        frame_point(f->o + 3 * (p->body - 1), f->R + 9 * (p->body - 1), p->p1, g->p1);
    }
}

/* The frame of a primitive for the cheap lower bounds: axis midpoint c, unit axis e, half length h;
 * returns the radius of its bounding sphere about c. */
static double axis_frame(const geo_shape *g, double *c, double *e, double *h)
{
    int i;
    for (i = 0; i < 3; i++) {
        c[i] = 0.5 * (g->p0[i] + g->p1[i]);
        e[i] = 0.5 * (g->p1[i] - g->p0[i]);
    }
    *h = sqrt(dot3(e, e));
    for (i = 0; i < 3; i++) e[i] = *h > 0.0 ? e[i] / *h : 0.0;
    return g->kind == GEO_CYLINDER ? sqrt(*h * *h + g->r * g->r) : *h + g->r;
}

/* Half the extent of a primitive's projection on the unit direction n (its support function):
 * h |e.n| + r (sphere, capsule), h |e.n| + r sqrt(1 - (e.n)^2) (flat cylinder). */
static double half_extent(int kind, const double *e, double h, double r, const double *n)
{
    double en = fabs(dot3(e, n));
    return h * en + (kind == GEO_CYLINDER ? r * sqrt(en < 1.0 ? 1.0 - en * en : 0.0) : r);
}

/* Displacement d, velocity v and acceleration acc of an obstacle at t (ca.h): piecewise linear
 * through the knots (held outside them, acceleration 0 at and between knots) + amp sin(omega t + phase). */
static void obstacle_motion(const ca_obstacle *ob, double t, double *d, double *v, double *acc)
{
    int i, j = 0, m = ob->nknots - 1;
    for (i = 0; i < 3; i++) d[i] = v[i] = acc[i] = 0.0;
    if (m == 0 || (m > 0 && t < ob->kt[0]))
        memcpy(d, ob->kx[0], 3 * sizeof *d);
    else if (m > 0 && t >= ob->kt[m])
        memcpy(d, ob->kx[m], 3 * sizeof *d);
    else if (m > 0) {
        double h, s;
        while (j < m - 1 && t >= ob->kt[j + 1]) j++;
        h = ob->kt[j + 1] - ob->kt[j];
        s = (t - ob->kt[j]) / h;
        for (i = 0; i < 3; i++) {
            d[i] = ob->kx[j][i] + s * (ob->kx[j + 1][i] - ob->kx[j][i]);
            v[i] = (ob->kx[j + 1][i] - ob->kx[j][i]) / h;
        }
    }
    for (i = 0; i < 3; i++) {
        double phi = ob->omega * t + ob->phase;
        d[i] += ob->amp[i] * sin(phi);
        v[i] += ob->amp[i] * ob->omega * cos(phi);
        acc[i] -= ob->amp[i] * ob->omega * ob->omega * sin(phi);
    }
}

/* ------------------------------------------------------------------ point Jacobians */
/* z axis and origin of joint k (0-based): modified DH: frame k+1 (link_frames index k); standard DH:
 * frame k (index k-1; the base {0} for k = 0) -- as rdm/loader.py `_point_jacobian`. */
static void joint_axis(const ca_sim *c, const frames *f, int k, double *z, double *o)
{
    int fi = c->standard_dh ? k - 1 : k, i;
    for (i = 0; i < 3; i++) {
        z[i] = fi < 0 ? (i == 2) : f->R[9 * fi + 3 * i + 2];
        o[i] = fi < 0 ? 0.0 : f->o[3 * fi + i];
    }
}

/* u^T J_ij^c(p) of the point p of `body` (3.3.13-3.3.14): entry k is u . (z_k x (p - o_k)) for a
 * revolute joint, u . z_k for a prismatic one, for the joints that move the body; 0 beyond. */
static void u_jacobian(const ca_sim *c, const frames *f, int body, const double *p, const double *u,
                       double *row)
{
    int k, moved = body < N ? body : N;     /* the tool (body n+1) moves with every joint */
    for (k = 0; k < N; k++) {
        double z[3], o[3], r[3], zr[3];
        row[k] = 0.0;
        if (k >= moved) continue;
        joint_axis(c, f, k, z, o);
        if (c->prismatic[k]) {
            row[k] = dot3(u, z);
            continue;
        }
        r[0] = p[0] - o[0], r[1] = p[1] - o[1], r[2] = p[2] - o[2];
        cross3(z, r, zr);
        row[k] = dot3(u, zr);
    }
}

/* Velocity and J-dot q-dot (acceleration at qdd = 0) of the material point p of `body`:
 * pdot = v_i + w_i x r, a = a_i + wd_i x r + w_i x (w_i x r), r = p - o_i (frames moving). */
static void point_motion(const frames *f, int body, const double *p, double *v, double *acc)
{
    double r[3], wr[3], wdr[3], wwr[3];
    const double *w, *wd;
    int i, fi = body - 1;
    if (body == 0) {
        for (i = 0; i < 3; i++) v[i] = acc[i] = 0.0;
        return;
    }
    w = f->w + 3 * fi, wd = f->wd + 3 * fi;
    for (i = 0; i < 3; i++) r[i] = p[i] - f->o[3 * fi + i];
    cross3(w, r, wr);
    cross3(wd, r, wdr);
    cross3(w, wr, wwr);
    for (i = 0; i < 3; i++) {
        v[i] = f->v[3 * fi + i] + wr[i];
        acc[i] = f->a[3 * fi + i] + wdr[i] + wwr[i];
    }
}

/* [J_P; J_O] of the tool frame (6 x n, row-major) from the same frames: J_P column k = z_k x (o_T - o_k)
 * or z_k, J_O column k = z_k or 0 (revolute / prismatic). */
static void main_jacobian(const ca_sim *c, const frames *f, double *J)
{
    const double *oT = f->o + 3 * N;
    int k, i;
    for (k = 0; k < N; k++) {
        double z[3], o[3], r[3], zr[3];
        joint_axis(c, f, k, z, o);
        for (i = 0; i < 3; i++) r[i] = oT[i] - o[i];
        cross3(z, r, zr);
        for (i = 0; i < 3; i++) {
            J[i * N + k] = c->prismatic[k] ? z[i] : zr[i];
            J[(3 + i) * N + k] = c->prismatic[k] ? 0.0 : z[i];
        }
    }
}

/* W_e = diag(wp, wo) of the main task's six rows [J_P; J_O] into we; returns how many are active (> 0). */
static int main_weights(const ca_sim *c, double *we)
{
    int i, m = 0;
    for (i = 0; i < 3; i++) we[i] = c->wp[i], we[3 + i] = c->wo[i];
    for (i = 0; i < 6; i++) m += we[i] > 0.0;
    return m;
}

/* ------------------------------------------------------------------ building blocks (also tests) */
double ca_jla_weight(double lo, double hi, double buf, double w0, double q, double *qlim)
{
    double d;
    if (q > hi - buf) {
        *qlim = hi;
        d = hi - q;
    } else if (q < lo + buf) {
        *qlim = lo;
        d = q - lo;
    } else {
        *qlim = q;
        return 0.0;
    }
    return d < 0.0 ? 0.5 * w0 : 0.25 * w0 * (1.0 + cos(CA_PI * d / buf));
}

/* Jacobi on M = J J^T (6 x 6 symmetric, PSD): sweeps of 15 rotations, each zeroing one off-diagonal
 * pair, until the off-diagonal part is below 1e-32 of the trace squared; sv = sqrt of the
 * eigenvalues. A sweep is 5 rounds of 3 rotations on disjoint index pairs (round-robin order): a
 * round's 3 rotation angles depend only on entries the other two leave alone, so they are computed
 * first, side by side (their square roots and divisions overlap), then applied. */
void ca_singular_values(const double *J, double *sv)
{
    static const int rounds[5][3][2] = {{{0, 1}, {2, 3}, {4, 5}}, {{0, 2}, {1, 4}, {3, 5}},
                                        {{0, 3}, {1, 5}, {2, 4}}, {{0, 4}, {1, 3}, {2, 5}},
                                        {{0, 5}, {1, 2}, {3, 4}}};
    double M[36], tr = 0.0;
    int i, j, k, sweep, rd;
    for (i = 0; i < 6; i++)
        for (j = i; j < 6; j++) {
            double s = 0.0;
            for (k = 0; k < N; k++) s += J[i * N + k] * J[j * N + k];
            M[i * 6 + j] = M[j * 6 + i] = s;
        }
    for (i = 0; i < 6; i++) tr += M[i * 6 + i];
    for (sweep = 0; sweep < 50; sweep++) {
        double off = 0.0;
        for (i = 0; i < 6; i++)
            for (j = i + 1; j < 6; j++) off += M[i * 6 + j] * M[i * 6 + j];
        if (!(off > 1e-32 * tr * tr)) break;
        for (rd = 0; rd < 5; rd++) {
            double t[3], sn[3], tau[3];
            for (i = 0; i < 3; i++) {                    /* the round's angles (NR's jacobi) */
                int p = rounds[rd][i][0], r = rounds[rd][i][1];
                double apr = M[p * 6 + r], theta, cs;
                if (apr == 0.0) {
                    t[i] = sn[i] = tau[i] = 0.0;
                    continue;
                }
                theta = (M[r * 6 + r] - M[p * 6 + p]) / (2.0 * apr);
                t[i] = (theta >= 0.0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                cs = 1.0 / sqrt(t[i] * t[i] + 1.0);
                sn[i] = t[i] * cs;
                tau[i] = sn[i] / (1.0 + cs);
            }
            for (i = 0; i < 3; i++) {                    /* M <- P^T M P, P the rotation in (p, r) */
                int p = rounds[rd][i][0], r = rounds[rd][i][1];
                double apr = M[p * 6 + r];
                if (t[i] == 0.0) continue;
                M[p * 6 + p] -= t[i] * apr;
                M[r * 6 + r] += t[i] * apr;
                M[p * 6 + r] = M[r * 6 + p] = 0.0;
                for (k = 0; k < 6; k++) {
                    double mp = M[k * 6 + p], mr = M[k * 6 + r];
                    if (k == p || k == r) continue;
                    M[k * 6 + p] = M[p * 6 + k] = mp - sn[i] * (mr + tau[i] * mp);
                    M[k * 6 + r] = M[r * 6 + k] = mr + sn[i] * (mp - tau[i] * mr);
                }
            }
        }
    }
    for (i = 0; i < 6; i++) sv[i] = M[i * 6 + i] > 0.0 ? sqrt(M[i * 6 + i]) : 0.0;
    for (i = 1; i < 6; i++)                          /* descending */
        for (j = i; j > 0 && sv[j] > sv[j - 1]; j--) {
            double s = sv[j];
            sv[j] = sv[j - 1];
            sv[j - 1] = s;
        }
}

/* ------------------------------------------------------------------ pairs and rows */
/* The placed scene of one instant: arm primitives, obstacles (and their velocity, acceleration) and
 * their axis frames. */
typedef struct scene {
    geo_shape arm[CA_MAX_PRIMS], obs[CA_MAX_OBS];
    double arm_c[CA_MAX_PRIMS][3], arm_e[CA_MAX_PRIMS][3], arm_h[CA_MAX_PRIMS], arm_R[CA_MAX_PRIMS];
    double obs_c[CA_MAX_OBS][3], obs_e[CA_MAX_OBS][3], obs_h[CA_MAX_OBS], obs_R[CA_MAX_OBS];
    double obs_v[CA_MAX_OBS][3], obs_a[CA_MAX_OBS][3];
} scene;

static void place_scene(const ca_sim *c, const frames *f, double t, scene *s)
{
    int i, k;
    for (i = 0; i < c->nprim; i++) {
        world_shape(f, &c->prim[i], &s->arm[i]);
        s->arm_R[i] = axis_frame(&s->arm[i], s->arm_c[i], s->arm_e[i], &s->arm_h[i]);
    }
    for (k = 0; k < c->nobs; k++) {
        const ca_obstacle *ob = &c->obs[k];
        double d[3];
        obstacle_motion(ob, t, d, s->obs_v[k], s->obs_a[k]);
        s->obs[k].kind = ob->kind;
        s->obs[k].r = ob->r;
        for (i = 0; i < 3; i++) {
            s->obs[k].p0[i] = ob->p0[i] + d[i];
            s->obs[k].p1[i] = ob->p1[i] + d[i];
        }
        s->obs_R[k] = axis_frame(&s->obs[k], s->obs_c[k], s->obs_e[k], &s->obs_h[k]);
    }
}

/* Pair p in the order of ca.h: arm primitive *ia and obstacle *ib = -1 - k, or arm primitive *ib. */
static void pair_members(const ca_sim *c, int p, int *ia, int *ib)
{
    int no = c->nobs * c->nprim;
    if (p < no) {
        *ia = p % c->nprim;
        *ib = -1 - p / c->nprim;
    } else {
        *ia = c->self_a[p - no];
        *ib = c->self_b[p - no];
    }
}

/* A lower bound of pair p's gap; *a, *b its shapes. The bounding spheres' distance if that is at
 * least `limit` (no square root); else separating axes: along any unit n the gap is at least
 * |(c_b - c_a).n| minus the two half extents; n = the line of the axis midpoints, e_a, e_b. If
 * that is below `limit` and a flat cylinder is in the pair, also the distance of the capsule hulls (a
 * cylinder lies inside the capsule of its axis and radius; geo_closest's exact segments branch,
 * ~20x cheaper than the GJK a rim contact of two cylinders takes). */
static double pair_bound(const ca_sim *c, const scene *s, int p, double limit, const geo_shape **a,
                         const geo_shape **b)
{
    int ia, ib, i, j;
    const double *cb, *eb, *dirs[3];
    double hb, rs, d[3], dn[3], len, lb = -CA_FAR;
    pair_members(c, p, &ia, &ib);
    *a = &s->arm[ia];
    *b = ib < 0 ? &s->obs[-1 - ib] : &s->arm[ib];
    cb = ib < 0 ? s->obs_c[-1 - ib] : s->arm_c[ib];
    eb = ib < 0 ? s->obs_e[-1 - ib] : s->arm_e[ib];
    hb = ib < 0 ? s->obs_h[-1 - ib] : s->arm_h[ib];
    rs = s->arm_R[ia] + (ib < 0 ? s->obs_R[-1 - ib] : s->arm_R[ib]);
    for (i = 0; i < 3; i++) d[i] = cb[i] - s->arm_c[ia][i];
    len = dot3(d, d);
    if (rs + limit <= 0.0 || len >= (rs + limit) * (rs + limit)) return sqrt(len) - rs;
    len = sqrt(len);
    for (i = 0; i < 3; i++) dn[i] = len > 0.0 ? d[i] / len : 0.0;
    dirs[0] = dn, dirs[1] = s->arm_e[ia], dirs[2] = eb;
    for (j = 0; j < 3; j++) {
        double g = fabs(dot3(d, dirs[j])) - half_extent((*a)->kind, s->arm_e[ia], s->arm_h[ia], (*a)->r, dirs[j])
                   - half_extent((*b)->kind, eb, hb, (*b)->r, dirs[j]);
        if (dot3(dirs[j], dirs[j]) > 0.5 && g > lb) lb = g;
    }
    if (lb < limit && ((*a)->kind == GEO_CYLINDER || (*b)->kind == GEO_CYLINDER)) {
        geo_shape ha = **a, hb = **b;
        geo_result g;
        if (ha.kind == GEO_CYLINDER) ha.kind = GEO_CAPSULE;
        if (hb.kind == GEO_CYLINDER) hb.kind = GEO_CAPSULE;
        geo_closest(&ha, &hb, &g);
        if (g.distance > lb) lb = g.distance;
    }
    return lb;
}

/* W_c of a row at `gap` with activation margin m: fixed wc, or Colbaugh (3.3.16)
 * W_c = k (1/g^2 - 1/m^2), g = max(gap, gap_floor), capped at wc_max (0 outside the margin).
 * The thesis' d_c - R_O is the distance from the critical point on the link to the obstacle
 * surface; our critical points lie on both surfaces (geo_closest), so d_c - R_O is the gap itself and
 * the thesis' SOI - R_O is the margin m = soi - r: W_c = 0 where the row activates, -> cap at contact. */
static double row_weight(const ca_sim *c, double gap, double m)
{
    double g, w;
    if (c->wc_mode == CA_WC_FIXED) return c->wc;
    g = gap > c->gap_floor ? gap : c->gap_floor;
    w = c->colbaugh_k * (1.0 / (g * g) - 1.0 / (m * m));
    return w > c->wc_max ? c->wc_max : (w > 0.0 ? w : 0.0);
}

/* A row of pair p (§A.4, §A.7) from critical points p_a, p_b and direction u (g: the pair's, or an end
 * row's), weight scale * W_c(gap), gap = the pair's: J_c = -u^T (J^c_a(p_a) - J^c_b(p_b)) with u the
 * unit critical direction a -> b (J^c_b = 0 for an obstacle), so that d(gap)/dt = J_c qdot + u^T pdot_k.
 * Level 0: J_c qdot ~ Zdot_r = -u^T pdot_k + repulsion (m - gap): no approach (repulsion 0, the thesis'
 * "inhibit motion towards"), or a push back to the margin m.
 * Level 1: J_c qdd ~ -kv_ca (gapdot - repulsion (m - gap)) - bias, with the bias of §A.7 for the
 * distance between the two material "core" points c_a = p_a - r_a u, c_b = p_b + r_b u (the centres of
 * the critical balls, D = |c_b - c_a| apart, direction u):
 *   gap'' = J_c qdd + u^T (a_b - a_a) + (|v_rel|^2 - gapdot^2) / D,  v_rel = v_b - v_a,  a_x = J-dot q-dot
 *   (the obstacle's acceleration for b an obstacle).
 * This is the exact second derivative for sphere-sphere pairs and for end-point features; where a
 * critical point slides along an axis it omits the (non-positive) sliding term. */
static void add_row(const ca_sim *c, const frames *f, const scene *s, int p, const geo_result *g, double gap,
                    double m, double scale, int level, double *J, double *w, double *target)
{
    double ua[N], ub[N], zr, vo[3] = {0.0, 0.0, 0.0};
    int ia, ib, k;
    pair_members(c, p, &ia, &ib);
    u_jacobian(c, f, c->prim[ia].body, g->pa, g->u, ua);
    if (ib >= 0)
        u_jacobian(c, f, c->prim[ib].body, g->pb, g->u, ub);
    else {
        for (k = 0; k < N; k++) ub[k] = 0.0;
        memcpy(vo, s->obs_v[-1 - ib], sizeof vo);
    }
    for (k = 0; k < N; k++) J[k] = -(ua[k] - ub[k]);
    *w = scale * row_weight(c, gap, m);
    zr = -dot3(g->u, vo) + c->repulsion * (m - gap);
    if (level == 0) {
        *target = zr;
        return;
    } else {
        double ca[3], cb[3], va[3], aa[3], vb[3], ab[3], vr[3], ar[3], D, gd, bias;
        const geo_shape *sb = ib < 0 ? &s->obs[-1 - ib] : &s->arm[ib];
        for (k = 0; k < 3; k++) {
            ca[k] = g->pa[k] - s->arm[ia].r * g->u[k];
            cb[k] = g->pb[k] + sb->r * g->u[k];
        }
        point_motion(f, c->prim[ia].body, ca, va, aa);
        if (ib >= 0)
            point_motion(f, c->prim[ib].body, cb, vb, ab);
        else {
            memcpy(vb, vo, sizeof vb);
            memcpy(ab, s->obs_a[-1 - ib], sizeof ab);
        }
        for (k = 0; k < 3; k++) {
            vr[k] = vb[k] - va[k];
            ar[k] = ab[k] - aa[k];
        }
        for (k = 0; k < 3; k++) cb[k] -= ca[k];
        D = sqrt(dot3(cb, cb));
        gd = dot3(g->u, vr);
        bias = dot3(g->u, ar) + (D > CA_MIN_CORE ? (dot3(vr, vr) - gd * gd) / D : 0.0);
        *target = -c->kv_ca * (gd - (zr + dot3(g->u, vo))) - bias;
    }
}

/* beta of the near-parallel blend (file header) for two primitives with axes (0: a sphere in the pair). */
static double parallel_blend(const scene *s, int ia, int ib)
{
    const double *eb = ib < 0 ? s->obs_e[-1 - ib] : s->arm_e[ib];
    double x[3], sn;
    if (!(dot3(s->arm_e[ia], s->arm_e[ia]) > 0.5 && dot3(eb, eb) > 0.5)) return 0.0;
    cross3(s->arm_e[ia], eb, x);
    sn = sqrt(dot3(x, x));
    if (sn <= CA_PAR_SIN0) return 1.0;
    if (sn >= CA_PAR_SIN1) return 0.0;
    return 0.5 * (1.0 + cos(CA_PI * (sn - CA_PAR_SIN0) / (CA_PAR_SIN1 - CA_PAR_SIN0)));
}

/* End row k (0, 1: ends p0, p1 of a's axis projected on b's; 2, 3: b's ends on a's) as a geo_result:
 * axis points x_a, x_b, u = (x_b - x_a) / |x_b - x_a|, distance |x_b - x_a| - r_a - r_b, surface points
 * x_a + r_a u, x_b - r_b u. Returns 0 if the two axis points coincide (no direction). */
static int end_row(const geo_shape *a, const geo_shape *b, int k, geo_result *g)
{
    const geo_shape *from = k < 2 ? a : b, *onto = k < 2 ? b : a;
    const double *e = k % 2 ? from->p1 : from->p0;
    double d[3], x[3], y[3], len, tt;
    int i;
    for (i = 0; i < 3; i++) d[i] = onto->p1[i] - onto->p0[i], y[i] = e[i] - onto->p0[i];
    tt = dot3(y, d) / dot3(d, d);
    tt = tt < 0.0 ? 0.0 : (tt > 1.0 ? 1.0 : tt);
    for (i = 0; i < 3; i++) x[i] = onto->p0[i] + tt * d[i];
    for (i = 0; i < 3; i++) g->u[i] = k < 2 ? x[i] - e[i] : e[i] - x[i];     /* a -> b */
    len = sqrt(dot3(g->u, g->u));
    if (!(len > 0.0)) return 0;
    for (i = 0; i < 3; i++) {
        g->u[i] /= len;
        g->pa[i] = (k < 2 ? e[i] : x[i]) + a->r * g->u[i];
        g->pb[i] = (k < 2 ? x[i] : e[i]) - b->r * g->u[i];
    }
    g->distance = len - a->r - b->r;
    g->method = -1;
    return 1;
}

/* Every pair at one instant: the active rows (obstacle pairs while gap < soi - r, self pairs while
 * gap < self_margin, when their kind of row is enabled), and the records of ca.h (gaps, minima,
 * counts). A pair is evaluated exactly (geo_closest) only if its lower bound (pair_bound) is inside
 * its margin, or below the running minimum of its group (an obstacle, or the self pairs), so the
 * minima are exact; the others keep the lower bound in gap[]. Every margin is >= 0, so every pair
 * with a negative bound is evaluated and n_overlap is exact too. Returns the number of rows or -1. */
static int collision_rows(ca_sim *c, const frames *f, double t, int level, double *J, double *w,
                          double *target)
{
    scene s;
    char exact[CA_MAX_PAIRS];
    int np = c->nobs * c->nprim + c->nself, nr = 0, p, gi;
    place_scene(c, f, t, &s);
    c->npairs = np;
    for (p = 0; p < np; p++) {
        const geo_shape *a, *b;
        int ia, ib, on;
        double m;
        pair_members(c, p, &ia, &ib);
        m = ib < 0 ? c->obs[-1 - ib].soi - c->obs[-1 - ib].r : c->self_margin;
        on = ib < 0 ? c->avoid_obstacles : c->self_collision;
        c->gap[p] = pair_bound(c, &s, p, m, &a, &b);
        exact[p] = c->gap[p] < m;
        if (exact[p]) {
            geo_result g;
            geo_closest(a, b, &g);
            c->gap[p] = g.distance;
            if (on && g.distance < m) {
                double beta = parallel_blend(&s, ia, ib);
                int k;
                if (nr + (beta < 1.0) + (beta > 0.0 ? 4 : 0) > CA_MAX_ROWS) {
                    snprintf(c->msg, sizeof c->msg, "more than %d active collision rows at t = %g s",
                             CA_MAX_ROWS, t);
                    return -1;
                }
                if (beta < 1.0) {
                    add_row(c, f, &s, p, &g, g.distance, m, 1.0 - beta, level, J + nr * N, w + nr, target + nr);
                    nr++;
                }
                for (k = 0; k < 4 && beta > 0.0; k++) {
                    geo_result ge;
                    if (!end_row(a, b, k, &ge)) continue;
                    add_row(c, f, &s, p, &ge, g.distance, m, 0.5 * beta, level, J + nr * N, w + nr, target + nr);
                    nr++;
                }
            }
        }
    }
    /* exact minima: per group (obstacle k: pairs k nprim .. (k+1) nprim - 1; self: the rest) */
    c->gap_min = CA_FAR, c->pair_min = -1, c->n_overlap = 0;
    for (gi = 0; gi <= c->nobs; gi++) {
        int lo = gi < c->nobs ? gi * c->nprim : c->nobs * c->nprim, hi = gi < c->nobs ? lo + c->nprim : np;
        double gmin = CA_FAR;
        int pmin = -1;
        const geo_shape *a, *b;
        for (p = lo; p < hi; p++)
            if (exact[p] && c->gap[p] < gmin) gmin = c->gap[p], pmin = p;
        for (p = lo; p < hi; p++) {
            geo_result g;
            if (exact[p] || c->gap[p] >= gmin) continue;
            c->gap[p] = pair_bound(c, &s, p, gmin, &a, &b);      /* with the hull bound below gmin */
            if (c->gap[p] >= gmin) continue;
            geo_closest(a, b, &g);
            c->gap[p] = g.distance;
            exact[p] = 1;
            if (g.distance < gmin) gmin = g.distance, pmin = p;
        }
        if (gi < c->nobs) c->gap_obs[gi] = gmin;
        else c->gap_self = gmin;
        if (gmin < c->gap_min) c->gap_min = gmin, c->pair_min = pmin;
    }
    for (gi = c->nobs; gi < CA_MAX_OBS; gi++) c->gap_obs[gi] = CA_FAR;
    for (p = 0; p < np; p++) c->n_overlap += exact[p] && c->gap[p] < 0.0;
    c->n_active = nr;
    return nr;
}

/* ------------------------------------------------------------------ optimisation and joint-combination rows */
/* Derivatives of the tool's Jacobian columns along "slots" (direction vectors in joint space: e_j for
 * d/dq_j, qd for d/dt at qdd = 0). For revolute joint j and a vector attached to the bodies after it,
 * d/dq_j is z_j x (.) (a derivation of the cross product), so with colP_k = z_k x (P - o_k):
 *   d colP_k / dq_j = z_j x colP_k (j < k, revolute j; 0 for prismatic j),  z_k x colP_j (j >= k),
 *   d z_k / dq_j = z_j x z_k (j < k, revolute j), 0 otherwise,
 * a prismatic column k being colP_k = z_k, colO_k = 0; higher derivatives by the Leibniz rule. */
typedef struct kin {
    double z[N][3], cp[N][3];               /* joint axes, J_P columns at the tool point */
    int rev[N];
} kin;

static void make_kin(const ca_sim *c, const frames *f, kin *K)
{
    const double *oT = f->o + 3 * N;
    int k;
    for (k = 0; k < N; k++) {
        double o[3], r[3];
        joint_axis(c, f, k, K->z[k], o);
        K->rev[k] = !c->prismatic[k];
        r[0] = oT[0] - o[0], r[1] = oT[1] - o[1], r[2] = oT[2] - o[2];
        if (K->rev[k]) cross3(K->z[k], r, K->cp[k]);
        else memcpy(K->cp[k], K->z[k], sizeof K->cp[k]);
    }
}

static void dz(const kin *K, int k, const double *const *sl, int ns, double *out);
static void dP(const kin *K, int k, const double *const *sl, int ns, double *out);

/* Leibniz: the derivative along sl (ns slots) of x_a x y_b, x = z_a (axis) and y = z_b or colP_b. */
static void d_cross(const kin *K, int a, int b, int b_is_col, const double *const *sl, int ns, double *out)
{
    int mask, i;
    out[0] = out[1] = out[2] = 0.0;
    for (mask = 0; mask < (1 << ns); mask++) {
        const double *s1[3] = {NULL, NULL, NULL}, *s2[3] = {NULL, NULL, NULL};
        double x[3], y[3], xy[3];
        int n1 = 0, n2 = 0;
        for (i = 0; i < ns; i++) {
            if (mask >> i & 1) s1[n1++] = sl[i];
            else s2[n2++] = sl[i];
        }
        dz(K, a, s1, n1, x);
        if (b_is_col) dP(K, b, s2, n2, y);
        else dz(K, b, s2, n2, y);
        cross3(x, y, xy);
        out[0] += xy[0], out[1] += xy[1], out[2] += xy[2];
    }
}

static void dz(const kin *K, int k, const double *const *sl, int ns, double *out)
{
    int j, i;
    double t[3];
    if (ns == 0) {
        memcpy(out, K->z[k], 3 * sizeof *out);
        return;
    }
    out[0] = out[1] = out[2] = 0.0;
    for (j = 0; j < k; j++) {
        if (!K->rev[j] || sl[0][j] == 0.0) continue;
        d_cross(K, j, k, 0, sl + 1, ns - 1, t);
        for (i = 0; i < 3; i++) out[i] += sl[0][j] * t[i];
    }
}

static void dP(const kin *K, int k, const double *const *sl, int ns, double *out)
{
    int j, i;
    double t[3];
    if (ns == 0) {
        memcpy(out, K->cp[k], 3 * sizeof *out);
        return;
    }
    if (!K->rev[k]) {
        dz(K, k, sl, ns, out);
        return;
    }
    out[0] = out[1] = out[2] = 0.0;
    for (j = 0; j < N; j++) {
        if (sl[0][j] == 0.0 || (j < k && !K->rev[j])) continue;
        if (j < k) d_cross(K, j, k, 1, sl + 1, ns - 1, t);
        else d_cross(K, k, j, 1, sl + 1, ns - 1, t);
        for (i = 0; i < 3; i++) out[i] += sl[0][j] * t[i];
    }
}

/* The derivative along sl of the main task's active rows act[0 .. N-2] of [J_P; J_O] (rows of R). */
static void d_rows(const kin *K, const int *act, const double *const *sl, int ns, double (*R)[N])
{
    int k, r;
    for (k = 0; k < N; k++) {
        double x[3], y[3] = {0.0, 0.0, 0.0};
        dP(K, k, sl, ns, x);
        if (K->rev[k]) dz(K, k, sl, ns, y);
        for (r = 0; r < N - 1; r++) R[r][k] = act[r] < 3 ? x[act[r]] : y[act[r] - 3];
    }
}

/* The generalised cross product of the N - 1 rows R: n_i = det [R; e_i^T], so det [R; n^T] = |n|^2 > 0
 * (the fixed sign convention of N_e; for N = 3 the cross product of the two rows). */
static void gcp(const double (*R)[N], double *n)
{
    int i, r, col, piv;
    for (i = 0; i < N; i++) {
        double M[N][N], det = 1.0;
        memcpy(M, R, (N - 1) * sizeof M[0]);
        for (col = 0; col < N; col++) M[N - 1][col] = col == i;
        for (col = 0; col < N; col++) {
            piv = col;
            for (r = col + 1; r < N; r++)
                if (fabs(M[r][col]) > fabs(M[piv][col])) piv = r;
            if (M[piv][col] == 0.0) {
                det = 0.0;
                break;
            }
            if (piv != col) {
                double tmp[N];
                memcpy(tmp, M[col], sizeof tmp);
                memcpy(M[col], M[piv], sizeof tmp);
                memcpy(M[piv], tmp, sizeof tmp);
                det = -det;
            }
            det *= M[col][col];
            for (r = col + 1; r < N; r++) {
                double fct = M[r][col] / M[col][col];
                int cc;
                for (cc = col; cc < N; cc++) M[r][cc] -= fct * M[col][cc];
            }
        }
        n[i] = det;
    }
}

static double dotn(const double *a, const double *b)
{
    double s = 0.0;
    int i;
    for (i = 0; i < N; i++) s += a[i] * b[i];
    return s;
}

/* x = -R^+ y = -R^T (R R^T)^-1 y for the N - 1 rows R (full row rank); returns -1 if R R^T is not
 * positive definite. */
static int neg_pinv(const double (*R)[N], const double *y, double *x)
{
    double M[(N - 1) * (N - 1)], z[N - 1];
    int i, j;
    for (i = 0; i < N - 1; i++) {
        z[i] = y[i];
        for (j = 0; j < N - 1; j++) M[i * (N - 1) + j] = dotn(R[i], R[j]);
    }
    if (rt_chol_solve(M, N - 1, z) != 0) return -1;
    for (j = 0; j < N; j++) {
        x[j] = 0.0;
        for (i = 0; i < N - 1; i++) x[j] -= R[i][j] * z[i];
    }
    return 0;
}

/* y = R x for the N - 1 rows R, plus `add` times the previous y (0 or 1). */
static void rows_times(const double (*R)[N], const double *x, double *y, int add)
{
    int i;
    for (i = 0; i < N - 1; i++) y[i] = (add ? y[i] : 0.0) + dotn(R[i], x);
}

/* Derivatives of psi along slots a = e_j, b = e_l, c = v, from sigma = s^T s, s_k = u . colP_k
 * (compatibility, psi = -1/sigma): s[m] holds s and its derivatives, indexed by the subset mask m of
 * {a, b, c} (bit 0 a, 1 b, 2 c); returns the derivative of psi along the slots of `mask`. */
static double compat_psi(const double (*s)[N], int mask)
{
    double sg[8] = {0.0}, S;
    int m, m1;
    for (m = 0; m < 8; m++) {                   /* sigma's derivatives: sum over splits of m */
        if ((m & mask) != m) continue;
        for (m1 = m;; m1 = (m1 - 1) & m) {
            sg[m] += dotn(s[m1], s[m & ~m1]);
            if (m1 == 0) break;
        }
    }
    S = sg[0];
    switch (mask) {
    case 1: case 2: case 4:
        return sg[mask] / (S * S);
    case 3: case 5: case 6: {
        int x = mask & -mask, y = mask & ~x;
        return -2.0 * sg[x] * sg[y] / (S * S * S) + sg[mask] / (S * S);
    }
    case 7:
        return 6.0 * sg[1] * sg[2] * sg[4] / (S * S * S * S)
               - 2.0 * (sg[3] * sg[4] + sg[5] * sg[2] + sg[6] * sg[1]) / (S * S * S) + sg[7] / (S * S);
    default:
        return -1.0 / S;
    }
}

/* u . dcolP_k along the slots, for every column k. */
static void u_cols(const kin *K, const double *u, const double *const *sl, int ns, double *s)
{
    int k;
    for (k = 0; k < N; k++) {
        double x[3];
        dP(K, k, sl, ns, x);
        s[k] = dot3(u, x);
    }
}

/* The optimisation row (2.3.26-2.3.28): Z = N_e^T g, g = dpsi/dq, J_c,l = dN_e/dq_l . g + N_e . dg/dq_l,
 * and with qd (v) Jdot_c,l = d/dt J_c,l = N_lv . g + N_l . g_v + N_v . g_l + N_e . g_lv (qdd = 0), all
 * analytic: N_e = n / |n|, n = gcp of the active rows J (J N_e = 0, |N_e| = 1), so with J^+ = J^T (J J^T)^-1
 *   N_a = -J^+ J_a N_e,   N_ab = -J^+ (J_ab N_e + J_a N_b + J_b N_a) - N_e (N_a . N_b)
 * (differentiate J N_e = 0 and N_e . N_e = 1), J_a the rows' derivative along a.
 * Returns -1 if the active rows are not n - 1 or are rank deficient (message in c->msg). */
static int opt_row(ca_sim *c, const frames *f, const double *q, const double *qd, double *Z, double *Jc,
                   double *Jcdot)
{
    kin K;
    int act[6], m = 0, i, j, l;
    double R0[N - 1][N], Rl[N - 1][N], Rv[N - 1][N], Rlv[N - 1][N], y[N - 1], we[6];
    double n0[N], Nn[N], Nl[N][N], Nv[N], Nlv[N][N], nu;
    double g[N], gl[N][N], gv[N], glv[N][N], e[N][N];
    if (main_weights(c, we) == N - 1)
        for (i = 0; i < 6; i++)
            if (we[i] > 0.0) act[m++] = i;
    if (m != N - 1) {
        snprintf(c->msg, sizeof c->msg, "the optimisation task needs exactly n - 1 = %d main-task rows "
                 "(wp, wo > 0), got %d", N - 1, main_weights(c, we));
        return -1;
    }
    make_kin(c, f, &K);
    memset(Nv, 0, sizeof Nv);                    /* the qd terms stay 0 without qd */
    memset(Nlv, 0, sizeof Nlv);
    memset(glv, 0, sizeof glv);
    for (i = 0; i < N; i++)
        for (j = 0; j < N; j++) e[i][j] = i == j;
    d_rows(&K, act, NULL, 0, R0);
    gcp((const double (*)[N])R0, n0);
    nu = sqrt(dotn(n0, n0));
    if (!(nu > 0.0)) {
        snprintf(c->msg, sizeof c->msg, "the optimisation task: the main-task rows are singular (no unique "
                 "null vector N_e)");
        return -1;
    }
    for (i = 0; i < N; i++) Nn[i] = n0[i] / nu;
    if (qd) {
        const double *sv[1] = {qd};
        d_rows(&K, act, sv, 1, Rv);
        rows_times((const double (*)[N])Rv, Nn, y, 0);
        if (neg_pinv((const double (*)[N])R0, y, Nv) != 0) goto singular;
    }
    for (l = 0; l < N; l++) {
        const double *sl[2] = {e[l], qd};
        d_rows(&K, act, sl, 1, Rl);
        rows_times((const double (*)[N])Rl, Nn, y, 0);
        if (neg_pinv((const double (*)[N])R0, y, Nl[l]) != 0) goto singular;
        if (qd) {
            double ab;
            d_rows(&K, act, sl, 2, Rlv);
            rows_times((const double (*)[N])Rlv, Nn, y, 0);
            rows_times((const double (*)[N])Rl, Nv, y, 1);
            rows_times((const double (*)[N])Rv, Nl[l], y, 1);
            if (neg_pinv((const double (*)[N])R0, y, Nlv[l]) != 0) goto singular;
            ab = dotn(Nl[l], Nv);
            for (i = 0; i < N; i++) Nlv[l][i] -= Nn[i] * ab;
        }
    }
    /* psi's gradient g, Hessian gl[l][j], and with qd glv[l][j] = d/dt of the Hessian */
    if (c->opt == CA_OPT_JLA_P) {
        double p = c->opt_p, psi = 0.0;
        for (j = 0; j < N; j++) {
            double x = (q[j] - c->opt_qc[j]) / c->opt_dq[j], ax = fabs(x), kp = pow(c->opt_k[j], p);
            double sg = x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0), d = c->opt_dq[j];
            psi += kp * pow(ax, p);
            g[j] = p * kp * pow(ax, p - 1.0) * sg / d;
            for (l = 0; l < N; l++) gl[l][j] = 0.0;
            gl[j][j] = p * (p - 1.0) * kp * pow(ax, p - 2.0) / (d * d);
            if (qd) glv[j][j] = p == 2.0 || ax == 0.0 ? 0.0
                               : p * (p - 1.0) * (p - 2.0) * kp * pow(ax, p - 3.0) * sg / (d * d * d) * qd[j];
        }
        c->opt_index = psi;
    } else {
        /* u . colP_k and its derivatives along e_j, e_l, v: s[mask] of compat_psi assembled per (j, l) */
        double s0[N], sj[N][N], svv[N], sjl[N][N][N], sjv[N][N], sjlv[N][N][N];
        const double *u = c->opt_u;
        for (i = 0; i < N; i++) s0[i] = dot3(u, K.cp[i]);
        if (qd) {
            const double *sl[1] = {qd};
            u_cols(&K, u, sl, 1, svv);
        }
        for (j = 0; j < N; j++) {
            const double *sl[2] = {e[j], qd};
            u_cols(&K, u, sl, 1, sj[j]);
            if (qd) u_cols(&K, u, sl, 2, sjv[j]);
            for (l = j; l < N; l++) {
                const double *s3[3] = {e[j], e[l], qd};
                u_cols(&K, u, s3, 2, sjl[j][l]);
                memcpy(sjl[l][j], sjl[j][l], sizeof sjl[j][l]);
                if (qd) {
                    u_cols(&K, u, s3, 3, sjlv[j][l]);
                    memcpy(sjlv[l][j], sjlv[j][l], sizeof sjlv[j][l]);
                }
            }
        }
        for (j = 0; j < N; j++)
            for (l = 0; l < N; l++) {
                double s[8][N];
                memcpy(s[0], s0, sizeof s[0]);
                memcpy(s[1], sj[j], sizeof s[1]);
                memcpy(s[2], sj[l], sizeof s[2]);
                memcpy(s[3], sjl[j][l], sizeof s[3]);
                if (qd) {
                    memcpy(s[4], svv, sizeof s[4]);
                    memcpy(s[5], sjv[j], sizeof s[5]);
                    memcpy(s[6], sjv[l], sizeof s[6]);
                    memcpy(s[7], sjlv[j][l], sizeof s[7]);
                }
                if (l == 0) g[j] = compat_psi((const double (*)[N])s, 1);
                gl[l][j] = compat_psi((const double (*)[N])s, 3);
                if (qd) glv[l][j] = compat_psi((const double (*)[N])s, 7);
            }
        c->opt_index = 1.0 / dotn(s0, s0);
    }
    *Z = dotn(Nn, g);
    for (j = 0; j < N; j++) gv[j] = qd ? dotn(gl[j], qd) : 0.0;     /* H symmetric: row j of H . v */
    for (l = 0; l < N; l++) {
        Jc[l] = dotn(Nl[l], g) + dotn(Nn, gl[l]);
        if (qd) Jcdot[l] = dotn(Nlv[l], g) + dotn(Nl[l], gv) + dotn(Nv, gl[l]) + dotn(Nn, glv[l]);
    }
    c->opt_z = *Z;
    return 0;
singular:
    snprintf(c->msg, sizeof c->msg, "the optimisation task: J_e J_e^T of the main-task rows is singular");
    return -1;
}

/* The optimisation and joint-combination rows after nr collision rows (ca_rows, ca_vel_step,
 * ca_reference): level 0 targets Zdot_r (optimisation -opt_kz Z, joint combination angle_k (angle - Z));
 * level 1 -kv_ca (J_c qd - Zdot_r) - Jdot_c qd. Jdot (rows as J, or NULL): also the rows' Jdot_c at qd
 * (ca_reference). Returns the new row count or -1. */
static int task_rows(ca_sim *c, const frames *f, double t, const double *q, const double *qd, int level, int nr,
                     double *J, double *Jdot, double *w, double *target)
{
    c->opt_z = c->opt_index = c->angle_z = 0.0;
    if (nr + (c->opt != CA_OPT_NONE) + (c->angle_task != 0) > CA_MAX_ROWS) {
        snprintf(c->msg, sizeof c->msg, "more than %d active additional-task rows at t = %g s", CA_MAX_ROWS, t);
        return -1;
    }
    if (c->opt != CA_OPT_NONE) {
        double Z, Jd_[N], *Jc = J + nr * N, *Jd = Jdot ? Jdot + nr * N : Jd_;
        if (opt_row(c, f, q, level || Jdot ? qd : NULL, &Z, Jc, Jd) != 0) return -1;
        w[nr] = c->opt_w;
        target[nr] = -c->opt_kz * Z;
        if (level) target[nr] = -c->kv_ca * (dotn(Jc, qd) - target[nr]) - dotn(Jd, qd);
        nr++;
    }
    if (c->angle_task) {
        double *Jc = J + nr * N;
        memcpy(Jc, c->angle_c, N * sizeof *Jc);
        if (Jdot) memset(Jdot + nr * N, 0, N * sizeof *Jdot);
        c->angle_z = dotn(Jc, q);
        w[nr] = c->angle_w;
        target[nr] = c->angle_k * (c->angle - c->angle_z);
        if (level) target[nr] = -c->kv_ca * (dotn(Jc, qd) - target[nr]);
        nr++;
    }
    return nr;
}

/* ------------------------------------------------------------------ the interface of ca.h */
/* level 0: velocity targets (qd unused, may be NULL); level 1: acceleration targets (qd needed). */
int ca_rows(ca_sim *c, double t, const double *q, const double *qd, int level, double *Jrows, double *w,
            double *target)
{
    frames f;
    int nr;
    if (level != 0 && (level != 1 || !qd)) {
        snprintf(c->msg, sizeof c->msg, "ca_rows: level must be 0, or 1 with qd");
        return -1;
    }
    place_frames(q, level ? qd : NULL, &f);
    nr = collision_rows(c, &f, t, level, Jrows, w, target);
    return nr < 0 ? -1 : task_rows(c, &f, t, q, qd, level, nr, Jrows, NULL, w, target);
}

int ca_point_kinematics(const ca_sim *c, const double *q, const double *qd, int body, const double *p_local,
                        double *p, double *v, double *J, double *jdot_qd)
{
    frames f;
    int i, k;
    if (body < 0 || body > N + 1 || !qd) return -1;
    for (i = 0; i < 3 * N; i++) J[i] = 0.0;
    if (body == 0) {
        for (i = 0; i < 3; i++) p[i] = p_local[i], v[i] = jdot_qd[i] = 0.0;
        return 0;
    }
    place_frames(q, qd, &f);
    frame_point(f.o + 3 * (body - 1), f.R + 9 * (body - 1), p_local, p);
    point_motion(&f, body, p, v, jdot_qd);
    for (i = 0; i < 3; i++) {
        double u[3] = {0.0, 0.0, 0.0}, row[N];
        u[i] = 1.0;
        u_jacobian(c, &f, body, p, u, row);
        for (k = 0; k < N; k++) J[i * N + k] = row[k];
    }
    return 0;
}

/* The velocity-level normal equations of (2.3.19) / (3.3.7-3.3.9): with the main-task rows J (6 x N,
 * weights we, targets x), nr additional rows Jr (weights wr, targets zr), W_v = wv I and the JLA rows
 * e_i of (2.4.4) (weight W_c,i, target jl_kc (q_m,i - q_i)):
 *   A = sum_k we_k J_k^T J_k + sum_r wr_r Jr_r^T Jr_r + W_v + W_JLA,  b = the same sums times the targets. */
static void normal_equations(const ca_sim *c, const double *q, const double *J, const double *we, const double *x,
                             int nr, const double *Jr, const double *wr, const double *zr, double wv, double *A,
                             double *b)
{
    int i, j, k;
    for (i = 0; i < N; i++) {
        b[i] = 0.0;
        for (j = 0; j < N; j++) A[i * N + j] = 0.0;
    }
    for (k = 0; k < 6; k++)
        for (i = 0; i < N; i++) {
            double wji = we[k] * J[k * N + i];
            b[i] += wji * x[k];
            for (j = 0; j < N; j++) A[i * N + j] += wji * J[k * N + j];
        }
    for (k = 0; k < nr; k++)
        for (i = 0; i < N; i++) {
            double wji = wr[k] * Jr[k * N + i];
            b[i] += wji * zr[k];
            for (j = 0; j < N; j++) A[i * N + j] += wji * Jr[k * N + j];
        }
    for (i = 0; i < N; i++) {
        A[i * N + i] += wv;
        if (c->jla) {
            double qm, wj = ca_jla_weight(c->jl_lo[i], c->jl_hi[i], c->jl_buf, c->jl_w0, q[i], &qm);
            A[i * N + i] += wj;
            b[i] += wj * c->jl_kc * (qm - q[i]);
        }
    }
}

/* d/dt of the JLA weight (2.4.4) of joint i at q moving at qd: w0/4 (1 + cos(pi d / buf)) with d the
 * distance to the nearer limit (d' = -qd above the upper buffer edge, +qd below the lower), 0 outside
 * the buffers and past the limit (w0/2 there). */
static double jla_weight_rate(double lo, double hi, double buf, double w0, double q, double qd)
{
    double d, dd;
    if (q > hi - buf) d = hi - q, dd = -qd;
    else if (q < lo + buf) d = q - lo, dd = qd;
    else return 0.0;
    return d < 0.0 ? 0.0 : -0.25 * w0 * sin(CA_PI * d / buf) * CA_PI / buf * dd;
}

/* Step of the central difference in time of the collision rows in ca_reference [s]: along (qd, 1) the
 * rows' J_c, W_c and Zdot_r are smooth between activation events; the truncation error is
 * O(CA_REF_H^2) of their third derivatives, the rounding O(1e-16 / CA_REF_H) (~1e-10 relative for
 * closed-form pairs; a GJK rim contact's tolerance divided by CA_REF_H for flat cylinders). */
#define CA_REF_H 1e-6

int ca_reference(ca_sim *c, double t, const double *q, const double *qd, const double *xr, const double *ar,
                 double *qd_r, double *qdd_r)
{
    frames f, fp, fm;
    kin K;
    double J[6 * N], Jd[6 * N], we[6], A[N * N], A2[N * N], qp[N], qm[N];
    double Jr[CA_MAX_ROWS * N], wr[CA_MAX_ROWS], zr[CA_MAX_ROWS];
    double Jp[CA_MAX_ROWS * N], wp[CA_MAX_ROWS], zp[CA_MAX_ROWS], Jm[CA_MAX_ROWS * N], wm[CA_MAX_ROWS],
        zm[CA_MAX_ROWS];
    double Jrd[CA_MAX_ROWS * N], wrd[CA_MAX_ROWS], zrd[CA_MAX_ROWS];   /* time derivatives */
    int i, j, k, r, nr, ncol, np, nm;
    if (c->wv_mode != CA_WV_FIXED) {
        snprintf(c->msg, sizeof c->msg, "ca_reference needs a fixed W_v (wv_mode fixed)");
        return -1;
    }
    for (i = 0; i < N; i++) qp[i] = q[i] + CA_REF_H * qd[i], qm[i] = q[i] - CA_REF_H * qd[i];
    place_frames(qp, NULL, &fp);
    place_frames(qm, NULL, &fm);
    np = collision_rows(c, &fp, t + CA_REF_H, 0, Jp, wp, zp);
    nm = collision_rows(c, &fm, t - CA_REF_H, 0, Jm, wm, zm);
    place_frames(q, qd, &f);
    ncol = collision_rows(c, &f, t, 0, Jr, wr, zr);       /* last: the records are those at (t, q) */
    if (np < 0 || nm < 0 || ncol < 0) return -1;
    for (r = 0; r < ncol; r++) {                            /* an activation event inside +-h: no rate */
        int same = np == ncol && nm == ncol;
        for (k = 0; k < N; k++)
            Jrd[r * N + k] = same ? (Jp[r * N + k] - Jm[r * N + k]) / (2.0 * CA_REF_H) : 0.0;
        wrd[r] = same ? (wp[r] - wm[r]) / (2.0 * CA_REF_H) : 0.0;
        zrd[r] = same ? (zp[r] - zm[r]) / (2.0 * CA_REF_H) : 0.0;
    }
    nr = task_rows(c, &f, t, q, qd, 0, ncol, Jr, Jrd, wr, zr);   /* their Jdot_c analytic */
    if (nr < 0) return -1;
    if (c->opt != CA_OPT_NONE) {                            /* row ncol */
        wrd[ncol] = 0.0;
        zrd[ncol] = -c->opt_kz * dotn(Jr + ncol * N, qd);
    }
    if (c->angle_task) {
        wrd[nr - 1] = 0.0;
        zrd[nr - 1] = -c->angle_k * dotn(c->angle_c, qd);
    }
    /* J_e, Jdot_e = sum_l qd_l dJ_e/dq_l (the columns' derivatives along qd) */
    main_jacobian(c, &f, J);
    make_kin(c, &f, &K);
    for (k = 0; k < N; k++) {
        const double *sl[1] = {qd};
        double x[3], y[3] = {0.0, 0.0, 0.0};
        dP(&K, k, sl, 1, x);
        if (K.rev[k]) dz(&K, k, sl, 1, y);
        for (i = 0; i < 3; i++) Jd[i * N + k] = x[i], Jd[(3 + i) * N + k] = y[i];
    }
    main_weights(c, we);
    normal_equations(c, q, J, we, xr, nr, Jr, wr, zr, c->wv, A, qd_r);      /* A_v, qd_r (2.3.19) */
    memcpy(A2, A, sizeof A);
    if (rt_chol_solve(A, N, qd_r) != 0) {
        snprintf(c->msg, sizeof c->msg, "ca_reference: A_v is not positive definite at t = %g s", t);
        return -1;
    }
    /* qdd_r (4.3.4 "A + B", with the Jdot^T and Wdot terms) */
    for (i = 0; i < N; i++) qdd_r[i] = 0.0;
    for (k = 0; k < 6; k++) {
        double ek = xr[k], ak = ar[k];                      /* xr - J_e qd_r, ar - Jdot_e qd_r */
        for (j = 0; j < N; j++) ek -= J[k * N + j] * qd_r[j], ak -= Jd[k * N + j] * qd_r[j];
        for (i = 0; i < N; i++) qdd_r[i] += we[k] * (J[k * N + i] * ak + Jd[k * N + i] * ek);
    }
    for (r = 0; r < nr; r++) {
        const double *Jc = Jr + r * N, *Jcd = Jrd + r * N;
        double e = zr[r] - dotn(Jc, qd_r), a = zrd[r] - dotn(Jcd, qd_r);
        for (i = 0; i < N; i++) qdd_r[i] += wr[r] * (Jc[i] * a + Jcd[i] * e) + wrd[r] * Jc[i] * e;
    }
    for (i = 0; c->jla && i < N; i++) {                     /* J_c = e_i: Zddot_r = -kc qd_i, Jdot_c = 0 */
        double ql, wj = ca_jla_weight(c->jl_lo[i], c->jl_hi[i], c->jl_buf, c->jl_w0, q[i], &ql);
        double wd = jla_weight_rate(c->jl_lo[i], c->jl_hi[i], c->jl_buf, c->jl_w0, q[i], qd[i]);
        double e = c->jl_kc * (ql - q[i]) - qd_r[i];
        qdd_r[i] += wj * (-c->jl_kc * qd[i]) + wd * e;
    }
    if (rt_chol_solve(A2, N, qdd_r) != 0) {
        snprintf(c->msg, sizeof c->msg, "ca_reference: A_v is not positive definite at t = %g s", t);
        return -1;
    }
    return 0;
}

/* One velocity-level configuration-control step (3.3.7-3.3.11):
 *   A = J_P^T W_P J_P + J_O^T W_O J_O + sum_r J_c,r^T W_c,r J_c,r + W_v + W_JLA,
 *   b = J_P^T W_P (Pdot^d + K_pp (P^d - P)) + J_O^T W_O (w^d + K_po e_O) + sum_r J_c,r^T W_c,r Zdot_r
 *       + W_JLA jl_kc (q_m - q),
 * e_O = 1/2 sum_k r_k x r_k^d (columns of R and R^d); W_v = wv I, or (wv_c / sigma_min) I capped at
 * wv_max (§A.3) with sigma_min the min(m, n)-th singular value of the m active rows of [J_P; J_O]
 * (wp, wo > 0; all six on REDIESTRO's); W_JLA = the (2.4.4) weights, Zdot_r,i = jl_kc (q_m,i - q_i)
 * (§A.4 [R]); qdot = A^-1 b by Cholesky. */
int ca_vel_step(ca_sim *c, double t, const double *q, const double *traj_row, double *qdot)
{
    frames f;
    double J[6 * N], sv[6], A[N * N], Jr[CA_MAX_ROWS * N], wr[CA_MAX_ROWS], zr[CA_MAX_ROWS];
    double xr[6], wt[6];
    const double *P, *R = NULL, *Rd = traj_row + CT_R;
    int i, k, nr;
    place_frames(q, NULL, &f);
    P = f.o + 3 * N, R = f.R + 9 * N;
    main_jacobian(c, &f, J);
    nr = main_weights(c, wt);
    for (k = 0; k < 6; k++)                         /* conditioning of the active rows only */
        for (i = 0; i < N && !(wt[k] > 0.0); i++) J[k * N + i] = 0.0;
    ca_singular_values(J, sv);
    main_jacobian(c, &f, J);
    nr = nr < N ? nr : N;                           /* the rank of m active rows is at most min(m, n) */
    c->sigma_min = nr > 0 ? sv[nr - 1] : 0.0;
    c->cond = c->sigma_min > 0.0 ? sv[0] / c->sigma_min : CA_FAR;
    c->wv_now = c->wv;
    if (c->wv_mode == CA_WV_TIME_VARYING)
        c->wv_now = c->sigma_min > 0.0 && c->wv_c / c->sigma_min < c->wv_max ? c->wv_c / c->sigma_min : c->wv_max;
    nr = collision_rows(c, &f, t, 0, Jr, wr, zr);
    if (nr >= 0) nr = task_rows(c, &f, t, q, NULL, 0, nr, Jr, NULL, wr, zr);
    if (nr < 0) return -1;
    for (i = 0; i < 3; i++) {
        double e[3];
        c->P[i] = P[i];
        c->ep[i] = traj_row[CT_P + i] - P[i];
        c->eo[i] = 0.0;
        for (k = 0; k < 3; k++) {                    /* r_k x r_k^d, columns k */
            double rk[3] = {R[k], R[3 + k], R[6 + k]}, rdk[3] = {Rd[k], Rd[3 + k], Rd[6 + k]};
            cross3(rk, rdk, e);
            c->eo[i] += 0.5 * e[i];
        }
    }
    for (i = 0; i < 3; i++) {
        xr[i] = traj_row[CT_V + i] + c->kpp * c->ep[i];           /* Pdot_r (3.3.10) */
        xr[3 + i] = traj_row[CT_W + i] + c->kpo * c->eo[i];       /* Omega_r (3.3.11) */
    }
    normal_equations(c, q, J, wt, xr, nr, Jr, wr, zr, c->wv_now, A, qdot);
    if (rt_chol_solve(A, N, qdot) != 0) {
        snprintf(c->msg, sizeof c->msg, "the configuration-control matrix is not positive definite at t = %g s", t);
        return -1;
    }
    return 0;
}

long ca_run(ca_sim *c, const double *q0, const double *traj, long nk, double dt, double *log)
{
    double q[N], qd[N];
    long k;
    int i;
    memcpy(q, q0, sizeof q);
    c->dt = dt;
    c->fault = 0;
    c->msg[0] = '\0';
    for (k = 0; k < nk; k++) {
        const double *tr = traj + k * CT_WIDTH;
        double *row = log + k * CL_WIDTH, t = (double)k * dt;
        if (ca_vel_step(c, t, q, tr, qd) != 0) {
            c->fault = 1;
            return k;
        }
        for (i = 0; i < N; i++)
            if (!rt_finite(qd[i])) {
                c->fault = 1;
                snprintf(c->msg, sizeof c->msg, "qdot[%d] is not finite at t = %g s", i, t);
                return k;
            }
        row[CL_t] = t;
        row[CL_gap_min] = c->gap_min;
        row[CL_pair_min] = c->pair_min;
        row[CL_gap_self] = c->gap_self;
        row[CL_n_active] = c->n_active;
        row[CL_n_overlap] = c->n_overlap;
        row[CL_cond] = c->cond;
        row[CL_sigma_min] = c->sigma_min;
        row[CL_wv] = c->wv_now;
        row[CL_opt_z] = c->opt_z;
        row[CL_opt_index] = c->opt_index;
        row[CL_angle_z] = c->angle_z;
        memcpy(row + CL_q, q, sizeof q);
        memcpy(row + CL_qd, qd, sizeof qd);
        memcpy(row + CL_P, c->P, sizeof c->P);
        memcpy(row + CL_Pd, tr + CT_P, 3 * sizeof *tr);
        memcpy(row + CL_ep, c->ep, sizeof c->ep);
        memcpy(row + CL_eo, c->eo, sizeof c->eo);
        memcpy(row + CL_gap_obs, c->gap_obs, sizeof c->gap_obs);
        for (i = 0; i < N; i++) q[i] += dt * qd[i];
    }
    return nk;
}

double ca_time_step(ca_sim *c, const double *qs, const double *traj, long n, double *us)
{
    struct timespec a, b;
    double qd[N], tot = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        clock_gettime(CLOCK_MONOTONIC, &a);
        ca_vel_step(c, (double)i * c->dt, qs + i * N, traj + i * CT_WIDTH, qd);
        clock_gettime(CLOCK_MONOTONIC, &b);
        us[i] = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
        tot += us[i];
    }
    return tot;
}
