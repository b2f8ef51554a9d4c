/* Closest points between convex primitives (sphere, capsule, flat-ended cylinder): geometry.c.
 * C99, no allocation, no globals; only <math.h>. Python: runtime/geometry.py (cffi). */
#ifndef RDM_GEOMETRY_H
#define RDM_GEOMETRY_H

enum geo_kind { GEO_SPHERE = 0, GEO_CAPSULE = 1, GEO_CYLINDER = 2 };

/* A primitive: p0, p1 = axis end points (a sphere: p0 = p1 = centre), r = radius. */
typedef struct geo_shape { int kind; double p0[3]; double p1[3]; double r; } geo_shape;

/* distance: signed (< 0 overlapping); pa, pb: critical points on the surfaces of a and b;
 * u: critical direction, unit, from a to b (pb - pa = distance * u up to the near-parallel blend and
 * the overlapping-cylinder estimate documented in geometry.c); method: which branch answered
 * (enum geo_method, for tests and diagnostics). */
typedef struct geo_result { double distance; double pa[3]; double pb[3]; double u[3]; int method; } geo_result;

enum geo_method {
    GEO_M_SEGMENTS = 0,        /* sphere/capsule pair: clamped segment-segment (exact, signed)           */
    GEO_M_POINT_CYLINDER = 1,  /* sphere-cylinder: closed form (exact, signed)                           */
    GEO_M_LATERAL = 2,         /* cylinder pair decided by its capsule hulls (contact on lateral surface) */
    GEO_M_GJK = 3,             /* separated cylinder pair by GJK (exact to GEO_GJK_REL_TOL)              */
    GEO_M_OVERLAP_LINE = 4,    /* capsule axis inside the cylinder: deepest axis point (sign exact)       */
    GEO_M_OVERLAP_DIRS = 5,    /* overlapping cylinder cores: least overlap over candidate directions    */
    GEO_M_RIM = 6              /* separated cylinder pair: rim contact by Newton, certified (duality gap) */
};

void geo_closest(const geo_shape *a, const geo_shape *b, geo_result *out);

/* n pairs at once. kinds: n ints each; a, b: n x 7 doubles (p0, p1, r); out: n x 10 doubles
 * (distance, pa, pb, u); method: n ints (may be NULL). */
void geo_closest_n(long n, const int *kind_a, const double *a, const int *kind_b, const double *b,
                   double *out, int *method);

#endif
