/* Closest points between convex primitives for collision avoidance (issue 9; thesis Sec. 3.2,
 * THESIS-SPEC §A.5-A.6).  One implementation, used by runtime/geometry.py and the control loop.
 *
 * Primitives: sphere (centre, radius), capsule (segment p0-p1 swept by a ball of radius r) and
 * cylinder (segment p0-p1, radius r, FLAT ends).  Output: signed distance, critical points on both
 * surfaces, critical direction u (unit, a -> b), pb - pa = distance * u.
 *
 * Sphere and capsule pairs (sphere = zero-length capsule): the clamped segment-segment routine
 * (Ericson 5.1.9, THESIS-SPEC §A.6 [R]) on the axes, minus the radii.  This is exact and signed: the
 * Minkowski difference of two capsules is a (flat) parallelogram swept by a ball of radius ra + rb,
 * so the penetration depth is ra + rb - (segment distance) even when the axes cross.
 * The thesis' cases are all reproduced by the clamping: both parameters interior = A-1 body-body
 * (feet of the common normal, 3.2.12-3.2.13); one clamped = A-2 base-body (end centre and its
 * clamped projection, 3.2.14-3.2.16); both clamped = A-3 base-base; zero axis distance = B
 * (intersecting axes, "B-1" has u = e_a x e_b); D = 0 = C (parallel).
 * A-3 as printed (3.2.17: the least of the four end-centre distances) is NOT conservative: an end of
 * one axis can be closest to the interior of the other although both common-normal feet are outside
 * (THESIS-SPEC §A.6: C_i on x, eta in [0,10]; C_j from (4,1,5) along (1,0,1)/sqrt2, length 3 sqrt2:
 * thesis 6.481, true 5.099, a missed collision).  We never use the end-centre rule: the clamped
 * routine re-projects the clamped parameter onto the other segment, which gives the true 5.099.
 * Near-parallel axes: the critical parameter is computed robustly (the interior solution and the
 * four end-to-segment candidates, the least distance wins), so the DISTANCE is exact at every angle.
 * The exact critical POINT of two overlapping near-parallel axes jumps from one end of the overlap
 * to the other when the angle changes sign (thesis Fig. 3.5, the "ill-conditioning" it answers with
 * two rows).  Our choice, continuous: with sin(nu) = |e_a x e_b| and w = min(1, sin(nu)/GEO_PARALLEL_BAND),
 * the reported parameters are s = w s* + (1 - w) s_mid (and the same for t), s_mid the midpoint of
 * the overlap of the other segment's projection (the clamped projections of its two ends), so at
 * nu = 0 (case C, infinitely many common normals) the points are the middle of the overlap, and they
 * move by O(nu / GEO_PARALLEL_BAND) of the length near it.  Inside the band the reported points are
 * off the exact minimiser: |pb - pa| exceeds the exact distance by at most about
 * (GEO_PARALLEL_BAND * L)^2 / (8 h); the distance itself stays exact.  Outside it they are exact.
 * The points are put exactly on the surfaces: axis point + r * (u projected into the normal cone of
 * the axis there: perpendicular to it at an interior parameter, outward at an end), which outside the
 * band changes only rounding.  When the axis points coincide (B, C, a centre on an axis: their
 * difference is below GEO_GJK_TOUCH of the coordinates, i.e. rounding noise) u is the fallback
 * direction (e_a x e_b, else perpendicular to an axis): the critical points are not unique there.
 *
 * Sphere-cylinder: closed form (closest point of a flat-ended cylinder: lateral surface, disk, or
 * rim; inside: the nearest of lateral surface and the two disks), exact and signed (the inner
 * parallel body of a convex set).  Thesis 3.2.22-3.2.25 treats an end as a hemisphere (conservative);
 * we use the flat disk.
 * Capsule-cylinder and cylinder-cylinder: first the capsule hulls (a cylinder is inside the capsule of
 * its axis and radius, so that distance is a lower bound); if the hull's critical point on every
 * cylinder lies on its lateral surface (u perpendicular to the axis), it is on the cylinder and the
 * distance is exact when they are apart (GEO_M_LATERAL; continuous treatment above applies); when they
 * overlap it is the hulls' depth: the sign is right (the witness points lie in both bodies) and the
 * magnitude at least the true depth (conservative; up to 0.8 deeper on the tests' unit-size pairs).
 * Otherwise the contact involves a rim (an end circle of a cylinder) or a segment core's end: rim_solve
 * minimises the distance from the facing rim of each cylinder to the other core by Newton on the rim
 * angle (started at the rim point along the hulls' direction) and takes the segment ends' closed form;
 * the least is accepted only if its duality gap certifies it (GEO_M_RIM: exact to GEO_GJK_REL_TOL plus
 * rounding, like GJK below); a rim point or segment end inside the other core proves an overlap (then
 * as below). Not certified (ties of rims, face on face, a wrong local minimum: 2 of the bench's 2048
 * random cylinder pairs): GJK on the support functions of the cores (segment for a capsule, the flat
 * cylinder itself), deterministic, at most GEO_GJK_MAX_ITER iterations, stopped when the duality gap
 * |v|^2 - v.w <= GEO_GJK_REL_TOL |v|^2 (distance relative error below GEO_GJK_REL_TOL / 2; the
 * points are then known to about its square root where the contact is nearly flat).  |v| below
 * GEO_GJK_TOUCH times the pair's size is an overlap (touching within that): on intersecting or
 * coincident axes |v| stalls at rounding level (1e-17) in a flat sub-simplex instead of reaching 0.
 * If the cores overlap: a capsule whose axis
 * enters the cylinder gets min_s sd(axis(s), cylinder) - r by golden section on the convex
 * point-distance (GEO_M_OVERLAP_LINE); two overlapping cylinders get minus the least overlap
 * h_a(u) + h_b(-u) over candidate directions (the axes, their cross product, the centre line and its
 * parts perpendicular to each axis; GEO_M_OVERLAP_DIRS).  Both are negative exactly when the bodies
 * overlap (sign exact); their magnitude is not the penetration depth (the second overestimates it,
 * which is conservative for avoidance; the first can underestimate it, by up to 0.08 in the tests).
 * Their points are on the surfaces (support points; the cylinder point nearest the deepest axis
 * point and the capsule point in the axis' normal cone) but not distance * u apart in general, and
 * not unique where faces tie.
 */
#include <math.h>

#include "geometry.h"

#define GEO_PARALLEL_BAND 1e-2      /* sin(nu) below which critical points blend to the overlap middle */
#define GEO_ROBUST_SIN2 1e-4        /* sin^2(nu) below which the end candidates are also evaluated       */
#define GEO_PARALLEL_SIN2 1e-20     /* sin^2(nu) treated as exactly parallel                             */
#define GEO_LATERAL_TOL 1e-12       /* |u.e| at most this: the hull's point is on the lateral surface    */
#define GEO_GJK_MAX_ITER 128
#define GEO_GJK_REL_TOL 1e-13
#define GEO_GJK_TOUCH 1e-12         /* |v| below this times the pair's size: overlap (or touching)        */
#define GEO_GOLDEN_ITER 80
#define GEO_CONE_SURE 1e-6          /* exact axis points this far apart (times the scale): u in the cones */

/* --- small vector helpers ------------------------------------------------------------------- */
static double dot(const double *x, const double *y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; }
static void sub(const double *x, const double *y, double *o) { o[0] = x[0] - y[0]; o[1] = x[1] - y[1]; o[2] = x[2] - y[2]; }
static void axpy(const double *x, double s, const double *y, double *o)   /* o = x + s y */
{ o[0] = x[0] + s * y[0]; o[1] = x[1] + s * y[1]; o[2] = x[2] + s * y[2]; }
static void cross(const double *x, const double *y, double *o)
{
    double t0 = x[1] * y[2] - x[2] * y[1], t1 = x[2] * y[0] - x[0] * y[2], t2 = x[0] * y[1] - x[1] * y[0];
    o[0] = t0; o[1] = t1; o[2] = t2;
}
static void copy3(const double *x, double *o) { o[0] = x[0]; o[1] = x[1]; o[2] = x[2]; }
static double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }
static double norm(const double *x) { return sqrt(dot(x, x)); }

/* a unit vector perpendicular to the unit vector e (deterministic) */
static void perpendicular(const double *e, double *o)
{
    double t[3] = {0.0, 0.0, 0.0};
    int k = fabs(e[0]) <= fabs(e[1]) ? (fabs(e[0]) <= fabs(e[2]) ? 0 : 2) : (fabs(e[1]) <= fabs(e[2]) ? 1 : 2);
    double n;
    t[k] = 1.0;
    cross(e, t, o);
    n = norm(o);
    o[0] /= n; o[1] /= n; o[2] /= n;
}

/* unit(x), or `fallback` (already unit) when x is zero */
static void unit_or(const double *x, const double *fallback, double *o)
{
    double n = norm(x);
    if (n > 0.0 && isfinite(n)) { o[0] = x[0] / n; o[1] = x[1] / n; o[2] = x[2] / n; }
    else copy3(fallback, o);
}

/* --- segment-segment ------------------------------------------------------------------------ */
typedef struct seg_pair {
    double s, t;            /* exact minimising parameters                         */
    double sb, tb;          /* reported (blended near parallel) parameters          */
    int blend;              /* sb, tb differ from s, t (inside GEO_PARALLEL_BAND)   */
    double h;               /* exact axis distance                                   */
    double dv[3];           /* Q(t) - P(s): h times the exact direction              */
    double d1[3], d2[3], sin2;
    double scale;           /* the pair's scale (scale_of), set by capsule_dir          */
} seg_pair;

static double seg_point_param(const double *p0, const double *d, double a, const double *x)
{
    double r[3];
    if (a <= 0.0) return 0.0;
    sub(x, p0, r);
    return clamp01(dot(r, d) / a);
}

static double pair_dist2(const double *P0, const double *d1, double s, const double *Q0, const double *d2, double t)
{
    double x[3], y[3], z[3];
    axpy(P0, s, d1, x);
    axpy(Q0, t, d2, y);
    sub(y, x, z);
    return dot(z, z);
}

static void segments(const double *P0, const double *P1, const double *Q0, const double *Q1, seg_pair *o)
{
    double *d1 = o->d1, *d2 = o->d2, r[3], a, e, f, c, b, D, s = 0.0, t = 0.0, sin2 = 0.0, smid = 0.0, tmid;
    sub(P1, P0, d1); sub(Q1, Q0, d2); sub(P0, Q0, r);
    o->blend = 0;
    a = dot(d1, d1); e = dot(d2, d2); f = dot(d2, r);
    c = dot(d1, r); b = dot(d1, d2);
    if (a <= 0.0 && e <= 0.0) { s = 0.0; t = 0.0; }
    else if (a <= 0.0) { s = 0.0; t = clamp01(f / e); }
    else if (e <= 0.0) { t = 0.0; s = clamp01(-c / a); }
    else {
        {   /* D = a e - b^2 = |d1 x d2|^2, computed as the latter: the difference cancels near parallel
             * (noise 1e-16 a e there, i.e. sin(nu) ~ 1e-8 for parallel axes, which moved the blend) */
            double n[3];
            cross(d1, d2, n);
            D = dot(n, n);
        }
        sin2 = D / (a * e);
        if (sin2 < GEO_PARALLEL_BAND * GEO_PARALLEL_BAND)
            smid = 0.5 * (clamp01(-c / a) + clamp01((b - c) / a));  /* middle of the overlap on P  */
        s = sin2 > GEO_PARALLEL_SIN2 ? clamp01((b * f - c * e) / D) : smid;   /* C: parallel */
        t = (b * s + f) / e;
        if (t < 0.0) { t = 0.0; s = clamp01(-c / a); }
        else if (t > 1.0) { t = 1.0; s = clamp01((b - c) / a); }
        if (sin2 < GEO_ROBUST_SIN2) {         /* near parallel: the interior formula loses digits */
            double best = pair_dist2(P0, d1, s, Q0, d2, t), cs[4], ct[4], dd;
            int k;
            cs[0] = 0.0; ct[0] = seg_point_param(Q0, d2, e, P0);
            cs[1] = 1.0; ct[1] = seg_point_param(Q0, d2, e, P1);
            cs[2] = seg_point_param(P0, d1, a, Q0); ct[2] = 0.0;
            cs[3] = seg_point_param(P0, d1, a, Q1); ct[3] = 1.0;
            for (k = 0; k < 4; k++) {
                dd = pair_dist2(P0, d1, cs[k], Q0, d2, ct[k]);
                if (dd < best) { best = dd; s = cs[k]; t = ct[k]; }
            }
        }
        if (sin2 < GEO_PARALLEL_BAND * GEO_PARALLEL_BAND) {
            double w = sqrt(sin2) / GEO_PARALLEL_BAND;
            tmid = 0.5 * (clamp01(f / e) + clamp01((f + b) / e));    /* middle of the overlap on Q */
            o->sb = w * s + (1.0 - w) * smid;
            o->tb = w * t + (1.0 - w) * tmid;
            o->blend = 1;
        }
    }
    o->s = s; o->t = t; o->sin2 = sin2;
    if (!o->blend) { o->sb = s; o->tb = t; }
    {
        double x[3], y[3];
        axpy(P0, s, d1, x); axpy(Q0, t, d2, y); sub(y, x, o->dv);
        o->h = norm(o->dv);
    }
}

/* the direction when the axes meet (B, C: the difference of the axis points is rounding noise):
 * B-1 e_a x e_b, else perpendicular to an axis, else x */
static void seg_fallback(const seg_pair *sp, double *o)
{
    double n[3], ex[3] = {1.0, 0.0, 0.0};
    if (sp->sin2 > GEO_PARALLEL_SIN2) { cross(sp->d1, sp->d2, n); unit_or(n, ex, o); }
    else if (dot(sp->d1, sp->d1) > 0.0) { unit_or(sp->d1, ex, n); perpendicular(n, o); }
    else if (dot(sp->d2, sp->d2) > 0.0) { unit_or(sp->d2, ex, n); perpendicular(n, o); }
    else copy3(ex, o);
}

/* --- cylinder helpers -------------------------------------------------------------------------- */
typedef struct cyl { double c[3], e[3], hl, r, p0[3]; } cyl;     /* centre, unit axis, half length */

static void make_cyl(const geo_shape *g, cyl *y)
{
    double d[3], L;
    sub(g->p1, g->p0, d);
    L = norm(d);
    y->c[0] = 0.5 * (g->p0[0] + g->p1[0]); y->c[1] = 0.5 * (g->p0[1] + g->p1[1]); y->c[2] = 0.5 * (g->p0[2] + g->p1[2]);
    if (L > 0.0) { double k = 1.0 / L; y->e[0] = k * d[0]; y->e[1] = k * d[1]; y->e[2] = k * d[2]; }
    else { y->e[0] = 0.0; y->e[1] = 0.0; y->e[2] = 1.0; }
    y->hl = 0.5 * L; y->r = g->r;
    copy3(g->p0, y->p0);
}

/* signed distance of x to the flat cylinder; q = closest surface point, n = outward unit normal there */
static double point_cylinder(const double *x, const cyl *y, double *q, double *n)
{
    double v[3], rad[3], z, rho, rh[3], dl, db, dt;
    sub(x, y->c, v);
    z = dot(v, y->e);
    axpy(v, -z, y->e, rad);
    axpy(rad, -dot(rad, y->e), y->e, rad);       /* again: near the axis rad is rounding noise */
    rho = norm(rad);
    if (rho <= GEO_GJK_TOUCH * (fabs(x[0]) + fabs(x[1]) + fabs(x[2]) + fabs(y->c[0]) + fabs(y->c[1]) + fabs(y->c[2])
                                + y->hl + y->r)) rho = 0.0;   /* on the axis (|.|_1: no square roots) */
    if (rho > 0.0) { double k = 1.0 / rho; rh[0] = k * rad[0]; rh[1] = k * rad[1]; rh[2] = k * rad[2]; }
    else perpendicular(y->e, rh);
    if (fabs(z) <= y->hl && rho <= y->r) {                /* inside or on the surface */
        dl = y->r - rho; db = z + y->hl; dt = y->hl - z;
        if (dl <= db && dl <= dt) {
            axpy(y->c, z, y->e, q); axpy(q, y->r, rh, q); copy3(rh, n); return -dl;
        }
        if (db <= dt) {
            axpy(x, -db, y->e, q); n[0] = -y->e[0]; n[1] = -y->e[1]; n[2] = -y->e[2]; return -db;
        }
        axpy(x, dt, y->e, q); copy3(y->e, n); return -dt;
    } else {                                              /* outside: lateral, disk or rim region */
        double sz = z >= 0.0 ? 1.0 : -1.0, dz = fabs(z) - y->hl, dr = rho - y->r;
        if (dz <= 0.0) {
            axpy(x, -dr, rh, q); copy3(rh, n); return dr;
        }
        n[0] = sz * y->e[0]; n[1] = sz * y->e[1]; n[2] = sz * y->e[2];
        if (dr <= 0.0) { axpy(x, -dz, n, q); return dz; }
        {
            double dist = sqrt(dr * dr + dz * dz), k = 1.0 / dist;
            axpy(y->c, sz * y->hl, y->e, q); axpy(q, y->r, rh, q);
            n[0] = k * (dr * rh[0] + dz * n[0]); n[1] = k * (dr * rh[1] + dz * n[1]); n[2] = k * (dr * rh[2] + dz * n[2]);
            return dist;
        }
    }
}

/* --- GJK on the cores ------------------------------------------------------------------------- */
typedef struct core { int kind; double p0[3], p1[3]; cyl y; } core;   /* segment (GEO_SPHERE/CAPSULE) or cylinder */

static void support(const core *k, const double *d, double *o)
{
    if (k->kind != GEO_CYLINDER) {
        double s[3];
        sub(k->p1, k->p0, s);
        copy3(dot(d, s) >= 0.0 ? k->p1 : k->p0, o);
    } else {
        double de = dot(d, k->y.e), w[3], wn;
        axpy(k->y.c, de >= 0.0 ? k->y.hl : -k->y.hl, k->y.e, o);
        axpy(d, -de, k->y.e, w);
        axpy(w, -dot(w, k->y.e), k->y.e, w);         /* again: w.e is rounding noise near the axis */
        wn = norm(w);
        if (wn > 1e-12 * norm(d)) axpy(o, k->y.r / wn, w, o);   /* else the disk centre (error <= 1e-12 r) */
    }
}

typedef struct simplex { int n; double w[4][3], a[4][3], b[4][3], l[4]; } simplex;

static void keep(simplex *S, const int *idx, const double *lam, int m)
{
    simplex T;
    int i;
    T.n = m;
    for (i = 0; i < m; i++) {
        copy3(S->w[idx[i]], T.w[i]); copy3(S->a[idx[i]], T.a[i]); copy3(S->b[idx[i]], T.b[i]); T.l[i] = lam[i];
    }
    *S = T;
}

/* closest point of triangle (i0, i1, i2) of S to the origin: indices and weights of the sub-simplex */
static int tri_closest(const simplex *S, int i0, int i1, int i2, int *idx, double *lam)
{
    const double *A = S->w[i0], *B = S->w[i1], *C = S->w[i2];
    double ab[3], ac[3], d1, d2, d3, d4, d5, d6, va, vb, vc, v, w, den;
    sub(B, A, ab); sub(C, A, ac);
    d1 = -dot(ab, A); d2 = -dot(ac, A);
    if (d1 <= 0.0 && d2 <= 0.0) { idx[0] = i0; lam[0] = 1.0; return 1; }
    d3 = -dot(ab, B); d4 = -dot(ac, B);
    if (d3 >= 0.0 && d4 <= d3) { idx[0] = i1; lam[0] = 1.0; return 1; }
    vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        v = d1 / (d1 - d3); idx[0] = i0; idx[1] = i1; lam[0] = 1.0 - v; lam[1] = v; return 2;
    }
    d5 = -dot(ab, C); d6 = -dot(ac, C);
    if (d6 >= 0.0 && d5 <= d6) { idx[0] = i2; lam[0] = 1.0; return 1; }
    vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        w = d2 / (d2 - d6); idx[0] = i0; idx[1] = i2; lam[0] = 1.0 - w; lam[1] = w; return 2;
    }
    va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6)); idx[0] = i1; idx[1] = i2; lam[0] = 1.0 - w; lam[1] = w; return 2;
    }
    den = va + vb + vc;
    if (!(den > 0.0)) {          /* degenerate (collinear) triangle: best edge */
        int bi[2] = {i0, i1};
        double bl[2] = {1.0, 0.0};
        int pairs[3][2] = {{i0, i1}, {i0, i2}, {i1, i2}}, k, m = 1;
        double best = dot(A, A);
        idx[0] = i0; lam[0] = 1.0;
        for (k = 0; k < 3; k++) {
            const double *P = S->w[pairs[k][0]], *Q = S->w[pairs[k][1]];
            double pq[3], L2, tt, x[3];
            sub(Q, P, pq); L2 = dot(pq, pq);
            tt = L2 > 0.0 ? clamp01(-dot(P, pq) / L2) : 0.0;
            axpy(P, tt, pq, x);
            if (dot(x, x) < best) { best = dot(x, x); bi[0] = pairs[k][0]; bi[1] = pairs[k][1]; bl[0] = 1.0 - tt; bl[1] = tt; m = 2; }
        }
        if (m == 2) { idx[0] = bi[0]; idx[1] = bi[1]; lam[0] = bl[0]; lam[1] = bl[1]; }
        return m;
    }
    v = vb / den; w = vc / den;
    idx[0] = i0; idx[1] = i1; idx[2] = i2; lam[0] = 1.0 - v - w; lam[1] = v; lam[2] = w;
    return 3;
}

static void combo(const simplex *S, double *v)
{
    int i;
    v[0] = v[1] = v[2] = 0.0;
    for (i = 0; i < S->n; i++) axpy(v, S->l[i], S->w[i], v);
}

/* reduce S to the sub-simplex nearest the origin; returns 1 if the origin is inside (overlap) */
static int reduce(simplex *S)
{
    int idx[4] = {0, 0, 0, 0}, m;             /* set by tri_closest; zeroed for gcc -O3's flow analysis */
    double lam[4] = {0.0, 0.0, 0.0, 0.0};
    if (S->n == 1) { S->l[0] = 1.0; return 0; }
    if (S->n == 2) {
        double ab[3], L2, t;
        sub(S->w[1], S->w[0], ab); L2 = dot(ab, ab);
        t = L2 > 0.0 ? -dot(S->w[0], ab) / L2 : 0.0;
        if (t <= 0.0) { idx[0] = 0; lam[0] = 1.0; keep(S, idx, lam, 1); }
        else if (t >= 1.0) { idx[0] = 1; lam[0] = 1.0; keep(S, idx, lam, 1); }
        else { S->l[0] = 1.0 - t; S->l[1] = t; }
        return 0;
    }
    if (S->n == 3) { m = tri_closest(S, 0, 1, 2, idx, lam); keep(S, idx, lam, m); return 0; }
    {   /* tetrahedron: faces with the origin outside (Ericson 5.1.6) */
        int faces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}}, k, any = 0, bm = 0, bidx[4];
        double best = HUGE_VAL, blam[4], e1[3], e2[3], e3[3], c23[3], vol, sc;
        int flat;
        sub(S->w[1], S->w[0], e1); sub(S->w[2], S->w[0], e2); sub(S->w[3], S->w[0], e3);
        cross(e2, e3, c23); vol = fabs(dot(e1, c23));
        sc = sqrt(dot(e1, e1) > dot(e2, e2) ? (dot(e1, e1) > dot(e3, e3) ? dot(e1, e1) : dot(e3, e3))
                                            : (dot(e2, e2) > dot(e3, e3) ? dot(e2, e2) : dot(e3, e3)));
        flat = vol <= 1e-9 * sc * sc * sc;      /* coplanar support points (flat faces): no inside test */
        for (k = 0; k < 4; k++) {
            const double *A = S->w[faces[k][0]], *B = S->w[faces[k][1]], *C = S->w[faces[k][2]], *D = S->w[faces[k][3]];
            double ab[3], ac[3], nrm[3], ad[3], sp, sd;
            sub(B, A, ab); sub(C, A, ac); cross(ab, ac, nrm); sub(D, A, ad);
            sp = -dot(A, nrm); sd = dot(ad, nrm);
            if (flat || (sp * sd <= 0.0 && !(sp == 0.0 && sd != 0.0))) {
                double x[3], tmp[3];
                int i, j;
                any = 1;
                m = tri_closest(S, faces[k][0], faces[k][1], faces[k][2], idx, lam);
                x[0] = x[1] = x[2] = 0.0;
                for (i = 0; i < m; i++) { copy3(S->w[idx[i]], tmp); axpy(x, lam[i], tmp, x); }
                if (dot(x, x) < best) {
                    best = dot(x, x); bm = m;
                    for (j = 0; j < m; j++) { bidx[j] = idx[j]; blam[j] = lam[j]; }
                }
            }
        }
        if (!any) return 1;
        keep(S, bidx, blam, bm);
        return 0;
    }
}

static double core_size(const core *k)
{
    double d[3];
    if (k->kind == GEO_CYLINDER) return 2.0 * (k->y.hl + k->y.r);
    sub(k->p1, k->p0, d);
    return norm(d);
}

/* GJK distance between cores; returns 1 on overlap, else fills pa, pb (closest points of the cores) */
static int gjk(const core *A, const core *B, double *pa, double *pb, double *dist)
{
    simplex S;
    simplex last;
    double v[3], d[3], nd[3], w[3], sa[3], sb[3], vv, lastv[3];
    int it, i;
    /* |v| stalls at rounding level (1e-17) instead of reaching 0 when the origin lies in a flat or
     * lower-dimensional sub-simplex (coincident or intersecting axes): below this it is an overlap */
    double size = core_size(A) + core_size(B) + norm(A->y.c) + norm(B->y.c), tiny2 = GEO_GJK_TOUCH * size;
    tiny2 *= tiny2;
    sub(B->p0, A->p0, d);                 /* first guess: a -> b */
    if (A->kind == GEO_CYLINDER && B->kind == GEO_CYLINDER) sub(B->y.c, A->y.c, d);
    if (dot(d, d) == 0.0) { d[0] = 1.0; d[1] = 0.0; d[2] = 0.0; }
    support(A, d, sa); nd[0] = -d[0]; nd[1] = -d[1]; nd[2] = -d[2]; support(B, nd, sb);
    S.n = 1; sub(sa, sb, S.w[0]); copy3(sa, S.a[0]); copy3(sb, S.b[0]); S.l[0] = 1.0;
    copy3(S.w[0], v);
    for (it = 0; it < GEO_GJK_MAX_ITER; it++) {
        vv = dot(v, v);
        if (vv <= tiny2) return 1;
        nd[0] = -v[0]; nd[1] = -v[1]; nd[2] = -v[2];
        support(A, nd, sa); support(B, v, sb); sub(sa, sb, w);
        if (vv - dot(v, w) <= GEO_GJK_REL_TOL * vv) break;           /* duality gap closed */
        for (i = 0; i < S.n; i++)
            if (S.w[i][0] == w[0] && S.w[i][1] == w[1] && S.w[i][2] == w[2]) break;
        if (i < S.n) break;                                            /* no new support point */
        last = S; copy3(v, lastv);
        copy3(w, S.w[S.n]); copy3(sa, S.a[S.n]); copy3(sb, S.b[S.n]); S.n++;
        if (reduce(&S)) return 1;
        combo(&S, v);
        if (dot(v, v) >= vv) { S = last; copy3(lastv, v); break; }    /* no progress (rounding): keep the best */
    }
    pa[0] = pa[1] = pa[2] = 0.0; pb[0] = pb[1] = pb[2] = 0.0;
    for (i = 0; i < S.n; i++) { axpy(pa, S.l[i], S.a[i], pa); axpy(pb, S.l[i], S.b[i], pb); }
    *dist = norm(v);
    return 0;
}

/* --- rim contacts: Newton on the rim angle, certified by the duality gap ------------------------- */
/* Distance from x to a core K (segment, or flat cylinder) with its derivatives along a curve through x:
 * returns d (< 0: x inside the cylinder), q the closest point, n = grad d (unit), and *hq = t^T H t,
 * H the Hessian of d at x, for the unit tangent t. Regions: the segment's interior (d = distance to
 * the line) or an end (to a point); the cylinder's lateral region (rho - r, rho the distance to the
 * axis), disk (|z| - hl) or rim (sqrt((rho - r)^2 + (|z| - hl)^2)). */
static double core_dist(const core *K, const double *x, const double *t, double *q, double *n, double *hq)
{
    double w[3], tn, tt = dot(t, t), d;
    if (K->kind != GEO_CYLINDER) {
        double s[3], ss, k, te;
        sub(K->p1, K->p0, s); ss = dot(s, s);
        sub(x, K->p0, w);
        k = ss > 0.0 ? dot(w, s) / ss : 0.0;
        if (k > 0.0 && k < 1.0) { axpy(K->p0, k, s, q); te = dot(t, s); te *= te / ss; }
        else { copy3(k <= 0.0 ? K->p0 : K->p1, q); te = 0.0; }
        sub(x, q, w); d = norm(w);
        if (!(d > 0.0)) return -1.0;                     /* on the segment: overlap */
        k = 1.0 / d;
        n[0] = k * w[0]; n[1] = k * w[1]; n[2] = k * w[2];
        tn = dot(t, n);
        *hq = (tt - te - tn * tn) * k;
        return d;
    } else {
        const cyl *y = &K->y;
        double z, az, rad[3], rho, irho, rh[3], te = dot(t, y->e), sz;
        sub(x, y->c, w);
        z = dot(w, y->e); az = fabs(z); sz = z >= 0.0 ? 1.0 : -1.0;
        axpy(w, -z, y->e, rad);
        rho = norm(rad);
        if (az <= y->hl && rho <= y->r) return -1.0;      /* inside: overlap */
        irho = rho > 0.0 ? 1.0 / rho : 0.0;
        rh[0] = irho * rad[0]; rh[1] = irho * rad[1]; rh[2] = irho * rad[2];
        if (az <= y->hl) {                                 /* lateral */
            d = rho - y->r;
            axpy(x, -d, rh, q); copy3(rh, n);
            tn = dot(t, n);
            *hq = (tt - te * te - tn * tn) * irho;
        } else if (rho <= y->r) {                          /* disk */
            d = az - y->hl;
            axpy(x, -sz * d, y->e, q);
            n[0] = sz * y->e[0]; n[1] = sz * y->e[1]; n[2] = sz * y->e[2];
            *hq = 0.0;
        } else {                                           /* rim */
            double dr = rho - y->r, dz = az - y->hl, tr = dot(t, rh);
            d = sqrt(dr * dr + dz * dz);
            axpy(y->c, sz * y->hl, y->e, q); axpy(q, y->r, rh, q);
            double id = 1.0 / d;
            n[0] = id * (dr * rh[0] + dz * sz * y->e[0]); n[1] = id * (dr * rh[1] + dz * sz * y->e[1]);
            n[2] = id * (dr * rh[2] + dz * sz * y->e[2]);
            tn = dot(t, n);
            *hq = (tr * tr + dr * (tt - te * te - tr * tr) * irho + te * te - tn * tn) * id;
        }
        return d;
    }
}

/* The least distance from the rim circle (centre c, unit normal e, radius r) to the core K, by Newton
 * on the angle from the rim point m0 (unit, perpendicular to e): f(th) = d(x(th)), x = c + r m(th),
 * f' = r n.tau, f'' = r^2 tau^T H tau - r n.m (tau = e x m). Steps are rotations by atan(step) (no
 * trigonometry; the same fixed point, quadratic convergence kept). Returns the distance, or -1 if a
 * rim point lies inside K; x, q: the rim point and its closest point of K. A local minimum: the
 * caller certifies it. */
#define GEO_RIM_ITER 24
static double rim_newton(const double *c, const double *e, double r, const double *m0, const core *K,
                         double *x, double *q)
{
    double m[3], tau[3], n[3], hq, f = 0.0, step, nm;
    int it;
    copy3(m0, m);
    for (it = 0; it < GEO_RIM_ITER; it++) {
        double f1, f2;
        cross(e, m, tau);
        axpy(c, r, m, x);
        f = core_dist(K, x, tau, q, n, &hq);
        if (f < 0.0) return -1.0;
        f1 = r * dot(n, tau); f2 = r * r * hq - r * dot(n, m);
        step = f2 > 0.0 ? -f1 / f2 : (f1 > 0.0 ? -0.5 : 0.5);
        if (step > 1.0) step = 1.0; else if (step < -1.0) step = -1.0;
        if (fabs(step) < 1e-9 || f1 == 0.0) return f;
        /* m, tau orthonormal, perpendicular to e: |m + step tau|^2 = 1 + step^2 (the drift out of
         * the plane and off unit length is rounding, a few 1e-16 over GEO_RIM_ITER steps) */
        nm = 1.0 / sqrt(1.0 + step * step);
        m[0] = nm * (m[0] + step * tau[0]); m[1] = nm * (m[1] + step * tau[1]); m[2] = nm * (m[2] + step * tau[2]);
    }
    cross(e, m, tau);
    axpy(c, r, m, x);
    f = core_dist(K, x, tau, q, n, &hq);
    return f < 0.0 ? -1.0 : f;
}

/* 1 if the points pa (of A), pb (of B), best apart, are certified closest: the distance is at least
 * the gap of the planes u.x = h_a(u) and u.x = -h_b(-u), u = (pb - pa) / best */
static int certified(const core *A, const core *B, double best, const double *pa, const double *pb, double size)
{
    double u[3], nu[3], sa[3], sb[3], k = 1.0 / best;
    if (!(best > GEO_GJK_TOUCH * size)) return 0;
    sub(pb, pa, u); u[0] *= k; u[1] *= k; u[2] *= k;
    nu[0] = -u[0]; nu[1] = -u[1]; nu[2] = -u[2];
    support(A, u, sa); support(B, nu, sb);
    return best - (dot(u, sb) - dot(u, sa)) <= GEO_GJK_REL_TOL * best + GEO_GJK_TOUCH * size;
}

/* A separated pair of cores (at least one a cylinder) whose contact is not lateral-lateral: the
 * closest points involve a rim (a cylinder's end circle) unless a segment's end meets a cylinder, so
 * the candidates are the rim facing the other body (of each cylinder, by rim_newton from the rim point
 * towards it along ue, the capsule hulls' direction a -> b) and the ends of a segment core (closed
 * form). After each candidate the least so far is certified by the duality gap of its direction u:
 * the distance is at least the gap of the planes u.x = h_a(u) and u.x = -h_b(-u); accepted if that is
 * within GEO_GJK_REL_TOL of it (plus GEO_GJK_TOUCH of the pair's scale, scale_of, for rounding).
 * Returns 1 (pa, pb, *dist filled), 0 (not certified: a tie of rims, a disk face on a disk face, a
 * wrong local minimum: GJK decides) or -1 (a rim point or segment end inside the other core: overlap). */
static int rim_solve(const core *A, const core *B, const double *ue, double size, double *pa, double *pb,
                     double *dist)
{
    double best = HUGE_VAL, x[3], q[3], d, z[3] = {0.0, 0.0, 0.0};
    int i, j, first;
    copy3(z, pa); copy3(z, pb);
    /* first the segment's ends (closed form), else the cylinder whose axis is more along ue (in the
     * common rim-lateral contact the rim's: the other's axis is nearly perpendicular to ue; measured
     * 15% faster than the other order on the bench's pairs); certified after each candidate */
    first = A->kind != GEO_CYLINDER ? 0 : (B->kind != GEO_CYLINDER || fabs(dot(ue, A->y.e)) <= fabs(dot(ue, B->y.e)));
    for (i = 0; i < 2; i++) {
        int k = i ^ first;
        const core *X = k ? B : A, *Y = k ? A : B;
        double sg = k ? -1.0 : 1.0;
        if (X->kind == GEO_CYLINDER) {
            const cyl *y = &X->y;
            double de = sg * dot(ue, y->e), c[3], m0[3], w[3], wn;
            axpy(y->c, de >= 0.0 ? y->hl : -y->hl, y->e, c);
            axpy(ue, -dot(ue, y->e), y->e, w);
            wn = norm(w);
            if (wn > 1e-9) { d = sg / wn; m0[0] = d * w[0]; m0[1] = d * w[1]; m0[2] = d * w[2]; }
            else perpendicular(y->e, m0);
            d = rim_newton(c, y->e, y->r, m0, Y, x, q);
            if (d < 0.0) return -1;
            if (d < best) { best = d; copy3(k ? q : x, pa); copy3(k ? x : q, pb); }
        } else {
            for (j = 0; j < 2; j++) {
                double n[3], hq;
                const double *p = j ? X->p1 : X->p0;
                d = core_dist(Y, p, z, q, n, &hq);
                if (d < 0.0) return -1;
                if (d < best) { best = d; copy3(k ? q : p, pa); copy3(k ? p : q, pb); }
            }
        }
        if (certified(A, B, best, pa, pb, size)) { *dist = best; return 1; }
    }
    return 0;
}

/* --- the pairs ---------------------------------------------------------------------------------- */
static void flip(geo_result *o)
{
    double t[3];
    copy3(o->pa, t); copy3(o->pb, o->pa); copy3(t, o->pb);
    o->u[0] = -o->u[0]; o->u[1] = -o->u[1]; o->u[2] = -o->u[2];
}

static void lerp(const double *p0, const double *p1, double s, double *o)
{ o[0] = p0[0] + s * (p1[0] - p0[0]); o[1] = p0[1] + s * (p1[1] - p0[1]); o[2] = p0[2] + s * (p1[2] - p0[2]); }

/* The unit direction nearest x in the normal cone of the segment p0 + s d, s in [0, 1], at s (so that
 * axis point + r * it lies on the capsule surface): s interior: x without its part along d; s = 0:
 * the same when x.d > 0; s = 1: when x.d < 0; a zero-length segment (sphere): x.  `fallback` (unit,
 * in the cone) when that is zero. */
static void cone_dir(const double *d, double s, const double *x, const double *fallback, double *o)
{
    double dd = dot(d, d), y[3], k;
    copy3(x, y);
    if (dd > 0.0) {
        k = dot(x, d);
        if ((s > 0.0 && s < 1.0) || (s <= 0.0 && k > 0.0) || (s >= 1.0 && k < 0.0)) {
            axpy(x, -k / dd, d, y);
            axpy(y, -dot(y, d) / dd, d, y);         /* again: rounding when x is nearly along d */
        }
    }
    unit_or(y, fallback, o);
}

/* cone_dir for the segment pair's axis a (side 1) or b (side -1), with its fallback direction (times
 * side), computed only if needed */
static void seg_cone(const seg_pair *sp, int side, const double *x, double *o)
{
    const double *d = side > 0 ? sp->d1 : sp->d2;
    double s = side > 0 ? sp->sb : sp->tb, dd = dot(d, d), k = dd > 0.0 ? dot(x, d) : 0.0;
    if (k * k > 1e-24 * dd && ((s > 0.0 && s < 1.0) || (s <= 0.0 && k > 0.0) || (s >= 1.0 && k < 0.0))) {
        double f[3];
        seg_fallback(sp, f);
        if (side < 0) { f[0] = -f[0]; f[1] = -f[1]; f[2] = -f[2]; }
        cone_dir(d, s, x, f, o);
    } else copy3(x, o);
}

/* |x|_1 of the end points and the radii: the pair's scale, for rounding thresholds (no square root) */
static double scale_of(const geo_shape *a, const geo_shape *b)
{
    int i;
    double s = a->r + b->r;
    for (i = 0; i < 3; i++) s += fabs(a->p0[i]) + fabs(a->p1[i]) + fabs(b->p0[i]) + fabs(b->p1[i]);
    return s;
}

/* the capsule hulls' segments and exact direction ue (the fallback when the axis points coincide
 * within GEO_GJK_TOUCH of the pair's scale: their difference is rounding noise, cases B and C) */
static void capsule_dir(const geo_shape *a, const geo_shape *b, seg_pair *sp, double *ue)
{
    segments(a->p0, a->p1, b->p0, b->p1, sp);
    sp->scale = scale_of(a, b);
    if (sp->h > GEO_GJK_TOUCH * sp->scale) {
        double k = 1.0 / sp->h;
        ue[0] = k * sp->dv[0]; ue[1] = k * sp->dv[1]; ue[2] = k * sp->dv[2];
    } else seg_fallback(sp, ue);
}

/* capsule hulls (sphere = zero-length capsule); method GEO_M_SEGMENTS. Returns the exact direction ue.
 * The points are put on the surfaces exactly: axis point + r * (u in the axis' normal cone there);
 * outside the near-parallel band that changes only rounding (the exact u is in both cones). */
static void capsules(const geo_shape *a, const geo_shape *b, const seg_pair *sp, const double *ue, geo_result *o)
{
    double ca[3], cb[3], m[3], nu[3];
    axpy(a->p0, sp->sb, sp->d1, ca); axpy(b->p0, sp->tb, sp->d2, cb);
    if (sp->blend) {
        double dv[3], h;
        sub(cb, ca, dv); h = norm(dv);
        if (h > GEO_GJK_TOUCH * sp->scale) { h = 1.0 / h; o->u[0] = h * dv[0]; o->u[1] = h * dv[1]; o->u[2] = h * dv[2]; }
        else copy3(ue, o->u);
    } else copy3(ue, o->u);
    o->distance = sp->h - a->r - b->r;
    nu[0] = -o->u[0]; nu[1] = -o->u[1]; nu[2] = -o->u[2];
    if (!sp->blend && sp->h > GEO_CONE_SURE * sp->scale) {
        /* the exact u of axis points this far apart is in both normal cones up to its rounding, a
         * part along an axis below 1e-10 (the points move by 1e-20 r); no test on u either: a
         * branch on it, taken or not at random, costs more than the rest of the pair */
        axpy(ca, a->r, o->u, o->pa);
        axpy(cb, b->r, nu, o->pb);
    } else {
        /* u unit: a part along the axis below 1e-12 of it moves the point by 1e-24 r; none when u
         * is in the cone: only then is it projected and normalised */
        seg_cone(sp, 1, o->u, m);
        axpy(ca, a->r, m, o->pa);
        seg_cone(sp, -1, nu, m);
        axpy(cb, b->r, m, o->pb);
    }
    o->method = GEO_M_SEGMENTS;
}

/* two spheres: the segments branch without its generality (the same answer) */
static void spheres(const geo_shape *a, const geo_shape *b, geo_result *o)
{
    double dv[3], h;
    sub(b->p0, a->p0, dv);
    h = norm(dv);
    o->distance = h - a->r - b->r;
    if (h > GEO_GJK_TOUCH * scale_of(a, b)) {
        double k = 1.0 / h;
        o->u[0] = k * dv[0]; o->u[1] = k * dv[1]; o->u[2] = k * dv[2];
    } else { o->u[0] = 1.0; o->u[1] = 0.0; o->u[2] = 0.0; }
    axpy(a->p0, a->r, o->u, o->pa);
    axpy(b->p0, -b->r, o->u, o->pb);
    o->method = GEO_M_SEGMENTS;
}

/* a sphere (a) and a capsule (b): the segments branch for a point (the same answer up to rounding;
 * the direction when the centre is on the axis: perpendicular to it) */
static void sphere_capsule(const geo_shape *s, const geo_shape *c, geo_result *o)
{
    double d[3], w[3], q[3], dv[3], nu[3], e, k, t, h, sc = scale_of(s, c);
    sub(c->p1, c->p0, d); sub(s->p0, c->p0, w);
    e = dot(d, d); k = dot(w, d);
    t = k <= 0.0 ? 0.0 : (k >= e ? 1.0 : k * (1.0 / e));     /* (1 / e beside the dot product) */
    axpy(c->p0, t, d, q);
    sub(q, s->p0, dv);
    h = norm(dv);
    o->distance = h - s->r - c->r;
    if (h > GEO_GJK_TOUCH * sc) {
        double ih = 1.0 / h;
        o->u[0] = ih * dv[0]; o->u[1] = ih * dv[1]; o->u[2] = ih * dv[2];
    } else {
        double ex[3] = {1.0, 0.0, 0.0}, n[3];
        if (e > 0.0) { unit_or(d, ex, n); perpendicular(n, o->u); } else copy3(ex, o->u);
    }
    axpy(s->p0, s->r, o->u, o->pa);
    nu[0] = -o->u[0]; nu[1] = -o->u[1]; nu[2] = -o->u[2];
    if (h <= GEO_CONE_SURE * sc                    /* else -u is in the cone (see capsules) */
        && (k = dot(nu, d), k * k > 1e-24 * e) && ((t > 0.0 && t < 1.0) || (t <= 0.0 && k > 0.0) || (t >= 1.0 && k < 0.0))) {
        double f[3] = {-o->u[0], -o->u[1], -o->u[2]}, ex[3] = {1.0, 0.0, 0.0}, n[3];
        if (e > 0.0) { unit_or(d, ex, n); perpendicular(n, f); f[0] = -f[0]; f[1] = -f[1]; f[2] = -f[2]; }
        cone_dir(d, t, nu, f, nu);
    }
    axpy(q, c->r, nu, o->pb);
    o->method = GEO_M_SEGMENTS;
}

static void sphere_cylinder(const geo_shape *s, const geo_shape *c, geo_result *o)   /* a = cylinder */
{
    cyl y;
    double q[3], n[3], sd;
    make_cyl(c, &y);
    sd = point_cylinder(s->p0, &y, q, n);
    o->distance = sd - s->r;
    copy3(q, o->pa); copy3(n, o->u);
    axpy(s->p0, -s->r, n, o->pb);
    o->method = GEO_M_POINT_CYLINDER;
}

/* the point on a cylinder's lateral surface: axis point + r * (u made perpendicular to the unit axis e) */
static void lateral_point(const geo_shape *g, const double *e, double s, const double *u, double sign, double *o)
{
    double c[3], up[3];
    lerp(g->p0, g->p1, s, c);
    axpy(u, -dot(u, e), e, up);
    if (norm(up) > 0.0) unit_or(up, u, up); else copy3(u, up);
    axpy(c, sign * g->r, up, o);
}

static void overlap_line(const geo_shape *cap, const geo_shape *cy, geo_result *o)    /* a = cylinder */
{
    cyl y;
    double lo = 0.0, hi = 1.0, g = 0.5 * (sqrt(5.0) - 1.0), x1, x2, f1, f2, q[3], n[3], x[3], sd, bs = 0.5;
    int k;
    make_cyl(cy, &y);
    x1 = hi - g * (hi - lo); x2 = lo + g * (hi - lo);
    lerp(cap->p0, cap->p1, x1, x); f1 = point_cylinder(x, &y, q, n);
    lerp(cap->p0, cap->p1, x2, x); f2 = point_cylinder(x, &y, q, n);
    for (k = 0; k < GEO_GOLDEN_ITER; k++) {
        if (f1 <= f2) { hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); lerp(cap->p0, cap->p1, x1, x); f1 = point_cylinder(x, &y, q, n); }
        else { lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); lerp(cap->p0, cap->p1, x2, x); f2 = point_cylinder(x, &y, q, n); }
    }
    {   /* the ends too: the convex minimum may sit on one */
        double cands[3] = {0.5 * (lo + hi), 0.0, 1.0}, best = HUGE_VAL;
        for (k = 0; k < 3; k++) {
            lerp(cap->p0, cap->p1, cands[k], x);
            sd = point_cylinder(x, &y, q, n);
            if (sd < best) { best = sd; bs = cands[k]; }
        }
        lerp(cap->p0, cap->p1, bs, x);
        sd = point_cylinder(x, &y, q, n);
    }
    o->distance = sd - cap->r;
    copy3(q, o->pa); copy3(n, o->u);
    {   /* on the capsule's surface: -n in the axis' normal cone (where the deepest point is a kink of
         * the cylinder's distance, n is not perpendicular to the axis and pb - pa is not d u) */
        double d[3], e[3], f[3], m[3], nn[3] = {-n[0], -n[1], -n[2]}, ex[3] = {1.0, 0.0, 0.0};
        sub(cap->p1, cap->p0, d); unit_or(d, ex, e); perpendicular(e, f);
        cone_dir(d, bs, nn, f, m);
        axpy(x, cap->r, m, o->pb);
    }
    o->method = GEO_M_OVERLAP_LINE;
}

static double overlap_along(const core *A, const core *B, const double *u, double *sa, double *sb)
{
    double nu[3] = {-u[0], -u[1], -u[2]};
    support(A, u, sa); support(B, nu, sb);
    return dot(sa, u) - dot(sb, u);
}

static void overlap_dirs(const core *A, const core *B, geo_result *o)
{
    double cand[8][3], d[3], t[3], sa[3], sb[3], best = HUGE_VAL, ex[3] = {1.0, 0.0, 0.0};
    int k, m = 0, sgn;
    copy3(A->y.e, cand[m++]); copy3(B->y.e, cand[m++]);
    cross(A->y.e, B->y.e, t); if (norm(t) > 1e-12) unit_or(t, ex, cand[m++]);
    sub(B->y.c, A->y.c, d);
    if (norm(d) > 0.0) {
        unit_or(d, ex, cand[m++]);
        axpy(d, -dot(d, A->y.e), A->y.e, t); if (norm(t) > 1e-12 * norm(d)) unit_or(t, ex, cand[m++]);
        axpy(d, -dot(d, B->y.e), B->y.e, t); if (norm(t) > 1e-12 * norm(d)) unit_or(t, ex, cand[m++]);
    }
    for (k = 0; k < m; k++)
        for (sgn = 1; sgn >= -1; sgn -= 2) {
            double u[3] = {sgn * cand[k][0], sgn * cand[k][1], sgn * cand[k][2]}, ov = overlap_along(A, B, u, sa, sb);
            if (ov < best) { best = ov; copy3(u, o->u); copy3(sa, o->pa); copy3(sb, o->pb); }
        }
    o->distance = -best;
    o->method = GEO_M_OVERLAP_DIRS;
}

static void to_core(const geo_shape *g, core *k)
{
    k->kind = g->kind;
    copy3(g->p0, k->p0);
    copy3(g->kind == GEO_SPHERE ? g->p0 : g->p1, k->p1);
    make_cyl(g, &k->y);
}

/* a and b with at least one cylinder, neither a sphere paired with a cylinder */
static void with_cylinder(const geo_shape *a, const geo_shape *b, geo_result *o)
{
    seg_pair sp;
    core A, B;
    double ue[3];
    int lat_a, lat_b;
    capsule_dir(a, b, &sp, ue);
    to_core(a, &A); to_core(b, &B);
    lat_a = a->kind != GEO_CYLINDER || fabs(dot(ue, A.y.e)) <= GEO_LATERAL_TOL;
    lat_b = b->kind != GEO_CYLINDER || fabs(dot(ue, B.y.e)) <= GEO_LATERAL_TOL;
    if (lat_a && lat_b) {                         /* A-1 (or C-1) on the lateral surfaces: exact */
        capsules(a, b, &sp, ue, o);
        if (a->kind == GEO_CYLINDER) lateral_point(a, A.y.e, sp.sb, o->u, 1.0, o->pa);
        if (b->kind == GEO_CYLINDER) lateral_point(b, B.y.e, sp.tb, o->u, -1.0, o->pb);
        o->method = GEO_M_LATERAL;
        return;
    }
    {
        double pa[3], pb[3], dist, dv[3];
        int rim;
        rim = rim_solve(&A, &B, ue, sp.scale, pa, pb, &dist);
        if (rim > 0 || (rim == 0 && !gjk(&A, &B, pa, pb, &dist))) {
            double ra = a->kind == GEO_CYLINDER ? 0.0 : a->r, rb = b->kind == GEO_CYLINDER ? 0.0 : b->r;
            sub(pb, pa, dv); unit_or(dv, ue, o->u);
            o->distance = dist - ra - rb;
            axpy(pa, ra, o->u, o->pa); axpy(pb, -rb, o->u, o->pb);
            o->method = rim > 0 ? GEO_M_RIM : GEO_M_GJK;
            return;
        }
        if (a->kind != GEO_CYLINDER) { overlap_line(a, b, o); flip(o); }
        else if (b->kind != GEO_CYLINDER) overlap_line(b, a, o);
        else overlap_dirs(&A, &B, o);
    }
}

void geo_closest(const geo_shape *a, const geo_shape *b, geo_result *out)
{
    if (a->kind == GEO_SPHERE && b->kind == GEO_SPHERE) { spheres(a, b, out); return; }
    if (a->kind == GEO_SPHERE && b->kind == GEO_CAPSULE) { sphere_capsule(a, b, out); return; }
    if (a->kind == GEO_CAPSULE && b->kind == GEO_SPHERE) { sphere_capsule(b, a, out); flip(out); return; }
    if (a->kind != GEO_CYLINDER && b->kind != GEO_CYLINDER) {
        seg_pair sp;
        double ue[3];
        capsule_dir(a, b, &sp, ue);
        capsules(a, b, &sp, ue, out);
        return;
    }
    if (a->kind == GEO_CYLINDER && b->kind == GEO_SPHERE) { sphere_cylinder(b, a, out); return; }
    if (a->kind == GEO_SPHERE && b->kind == GEO_CYLINDER) { sphere_cylinder(a, b, out); flip(out); return; }
    with_cylinder(a, b, out);
}

void geo_closest_n(long n, const int *kind_a, const double *a, const int *kind_b, const double *b,
                   double *out, int *method)
{
    long i;
    int k;
    for (i = 0; i < n; i++) {
        geo_shape A, B;
        geo_result r;
        const double *x = a + 7 * i, *y = b + 7 * i;
        double *o = out + 10 * i;
        A.kind = kind_a[i]; B.kind = kind_b[i];
        for (k = 0; k < 3; k++) { A.p0[k] = x[k]; A.p1[k] = x[3 + k]; B.p0[k] = y[k]; B.p1[k] = y[3 + k]; }
        A.r = x[6]; B.r = y[6];
        if (A.kind == GEO_SPHERE) copy3(A.p0, A.p1);
        if (B.kind == GEO_SPHERE) copy3(B.p0, B.p1);
        geo_closest(&A, &B, &r);
        o[0] = r.distance;
        for (k = 0; k < 3; k++) { o[1 + k] = r.pa[k]; o[4 + k] = r.pb[k]; o[7 + k] = r.u[k]; }
        if (method) method[i] = r.method;
    }
}
