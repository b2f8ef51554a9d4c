"""runtime.geometry (csrc/geometry.c) against coal (FCL/hpp-fcl's successor) on seeded random pairs, and
against an independent support-function check (support_distance) where coal fails or is wrong; plus
properties (symmetry, rigid motion, parallel continuity, points on surfaces), the thesis' A-3
counter-example and bad input."""
import numpy as np
import pytest

from rdm.errors import RdmInputError
from runtime.geometry import (CAPSULE, CYLINDER, METHODS, SPHERE, Capsule, Cylinder, Sphere, closest,
                              closest_arrays, closest_full, closest_many)

coal = pytest.importorskip("coal")
N = 10_000
KINDS = [(SPHERE, SPHERE), (SPHERE, CAPSULE), (CAPSULE, CAPSULE), (SPHERE, CYLINDER), (CAPSULE, CYLINDER),
         (CYLINDER, CYLINDER)]
KIND_NAMES = ("sphere", "capsule", "cylinder")
COAL_TOL = 1e-9          # coal's gjk/epa tolerance in these tests


def _frame(e):
    e = e / np.linalg.norm(e)
    t = np.eye(3)[np.argmin(abs(e))]
    x = np.cross(e, t)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(e, x), e])


def _coal(kind, row):
    p0, p1, r = row[:3], row[3:6], row[6]
    if kind == SPHERE:
        return coal.Sphere(r), coal.Transform3s(np.eye(3), p0.copy())
    g = (coal.Capsule if kind == CAPSULE else coal.Cylinder)(r, np.linalg.norm(p1 - p0))   # (radius, full length)
    return g, coal.Transform3s(_frame(p1 - p0), (p0 + p1) / 2)


def coal_distance(ka, a, kb, b):
    req = coal.DistanceRequest()
    req.gjk_tolerance = req.epa_tolerance = COAL_TOL
    req.gjk_max_iterations = req.epa_max_iterations = 1000
    out = np.empty(len(a))
    for i in range(len(a)):
        g1, t1 = _coal(ka, a[i])
        g2, t2 = _coal(kb, b[i])
        out[i] = coal.distance(g1, t1, g2, t2, req, coal.DistanceResult())
    return out


def random_pairs(rng, ka, kb, n):
    """n pairs: a third generic, the rest degenerate (parallel, anti-parallel, coincident axes,
    intersecting axes, one inside the other)."""
    def shape(kind, m):
        p0 = rng.uniform(-1, 1, (m, 3))
        d = rng.normal(size=(m, 3))
        d /= np.linalg.norm(d, axis=1)[:, None]
        p1 = p0 + rng.uniform(0.05, 1.5, m)[:, None] * d if kind != SPHERE else p0.copy()
        return np.column_stack([p0, p1, rng.uniform(0.01, 0.5, m)])
    a, b = shape(ka, n), shape(kb, n)
    da, db = a[:, 3:6] - a[:, :3], b[:, 3:6] - b[:, :3]
    k = np.arange(n) % 6
    if ka != SPHERE and kb != SPHERE:
        for sel, sign in ((k == 1, 1.0), (k == 2, -1.0)):          # parallel / anti-parallel axes
            lb = np.linalg.norm(db[sel], axis=1) / np.linalg.norm(da[sel], axis=1)
            b[sel, 3:6] = b[sel, :3] + sign * da[sel] * lb[:, None]
        sel = k == 3                                                # coincident axes (same line)
        lb = np.linalg.norm(db[sel], axis=1) / np.linalg.norm(da[sel], axis=1)
        off = rng.uniform(-1.5, 1.5, sel.sum())[:, None]
        b[sel, :3] = a[sel, :3] + off * da[sel]
        b[sel, 3:6] = b[sel, :3] + da[sel] * lb[:, None]
    if ka != SPHERE:
        sel = k == 4                                                # b's axis through a point of a's axis
        x = a[sel, :3] + rng.uniform(0, 1, sel.sum())[:, None] * da[sel]
        shift = x - (b[sel, :3] + rng.uniform(0, 1, sel.sum())[:, None] * (b[sel, 3:6] - b[sel, :3]))
        b[sel, :6] += np.hstack([shift, shift])
    sel = k == 5                                                    # b small, inside a
    c = a[sel, :3] + 0.5 * (a[sel, 3:6] - a[sel, :3])
    half = 0.2 * a[sel, 6:7] * (b[sel, 3:6] - b[sel, :3]) / np.maximum(np.linalg.norm(b[sel, 3:6] - b[sel, :3], axis=1), 1e-300)[:, None]
    b[sel, :3], b[sel, 3:6], b[sel, 6] = c - half, c + half, 0.2 * a[sel, 6]
    if kb == SPHERE:
        b[:, 3:6] = b[:, :3]
    return a, b


def solve(ka, a, kb, b):
    out, method = closest_arrays(np.full(len(a), ka), a, np.full(len(b), kb), b)
    return out, method


def support(kind, row, U):
    """Support function h(u) = max over the shape of u.x, for unit directions U (m, 3)."""
    p0, p1, r = row[:3], row[3:6], row[6]
    if kind != CYLINDER:
        return np.maximum(U @ p0, U @ p1) + r
    e = p1 - p0
    L = np.linalg.norm(e)
    # |u x e|, not sqrt(1 - (u.e)^2): that is off by r sqrt(eps) ~ 5e-9 near the axis direction
    return U @ ((p0 + p1) / 2) + L / 2 * np.abs(U @ (e / L)) + r * np.linalg.norm(np.cross(U, e / L), axis=1)


def support_distance(ka, a, kb, b, m=20000, seed=0):
    """The independent check: the signed distance is max over unit u of -(h_a(u) + h_b(-u)) (a separating
    plane's gap when apart; minus the least overlap, i.e. the penetration depth, when overlapping), from the
    support functions alone: a Fibonacci grid of m directions, then a shrinking random local search
    (deterministic). Exact up to the search's resolution (a few 1e-9 here); it can only come out low."""
    i = np.arange(m) + 0.5
    phi, th = np.arccos(1 - 2 * i / m), np.pi * (1 + 5 ** 0.5) * i
    U = np.column_stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)])
    axes = [(r[3:6] - r[:3]) / np.linalg.norm(r[3:6] - r[:3]) for k, r in ((ka, a), (kb, b)) if k != SPHERE]
    for e in axes:        # h is not smooth at u = +-e (apex) and on u.e = 0 (ridge): search those too
        U = np.vstack([U, e, -e])
    g = -(support(ka, a, U) + support(kb, b, -U))
    k = np.argmax(g)
    u, best, step = U[k], g[k], 0.05
    rng = np.random.default_rng(seed)
    while step > 1e-12:
        c = u + step * rng.normal(size=(64, 3))
        c = np.vstack([c] + [c - np.outer(c @ e, e) for e in axes])
        c /= np.linalg.norm(c, axis=1)[:, None]
        gc = -(support(ka, a, c) + support(kb, b, -c))
        j = np.argmax(gc)
        if gc[j] > best:
            best, u = gc[j], c[j]
        else:
            step *= 0.9
    return best


@pytest.mark.parametrize("ka,kb", KINDS, ids=lambda k: ("sphere", "capsule", "cylinder")[k])
def test_against_coal(ka, kb):
    """Against coal on 10^4 pairs per kind; where coal fails or is wrong, against the independent
    support-function check (support_distance) instead: coal's EPA returns -DBL_MAX on some overlapping
    capsule-cylinder and cylinder-cylinder pairs, and on overlapping sphere-cylinder pairs its depth is
    wrong (up to 0.3 deeper than the true one, which ours and the independent check agree on to 1e-8)."""
    rng = np.random.default_rng(1000 + 10 * ka + kb)
    a, b = random_pairs(rng, ka, kb, N)
    out, method = solve(ka, a, kb, b)
    ref = coal_distance(ka, a, kb, b)
    d = out[:, 0]
    ok = np.abs(ref) < 1e300                      # coal's EPA returns -DBL_MAX on some overlapping pairs
    clear = np.abs(ref) > 1e-7                    # touching within coal's tolerance: either answer
    assert np.array_equal((d <= 0)[ok & clear], (ref <= 0)[ok & clear]), "in collision? differs"
    for i in np.flatnonzero(~(ok & clear)):       # the independent check decides these
        s = support_distance(ka, a[i], kb, b[i])
        assert abs(s) < 1e-9 or (d[i] <= 0) == (s <= 0), f"pair {i}: ours {d[i]:.3g}, independent {s:.3g}"
    if (ka, kb) == (SPHERE, CYLINDER):            # the exact depth, where coal's is wrong: a sample
        for i in np.flatnonzero(d < 0)[:100]:
            s = support_distance(ka, a[i], kb, b[i])
            assert -1e-12 <= d[i] - s <= 1e-7, f"pair {i}: ours {d[i]:.10f}, independent {s:.10f}"
    if CYLINDER in (ka, kb) and SPHERE not in (ka, kb):   # GJK's distance is an upper bound, the check's a lower
        for i in np.flatnonzero(d > 1e-7)[:60]:
            s = support_distance(ka, a[i], kb, b[i])
            assert -1e-12 <= d[i] - s <= 1e-9, f"pair {i}: ours {d[i]:.12f}, independent {s:.12f}"
    if CYLINDER in (ka, kb) and SPHERE not in (ka, kb):
        # overlapping, decided by the capsule hulls (lateral) or candidate directions: at least as deep as
        # the true depth (conservative; measured up to 0.8 deeper). The deepest-axis-point estimate
        # (overlap-line) is only sign-right: measured up to 0.08 shallower.
        for i in np.flatnonzero((d < 0) & ((method == 2) | (method == 5)))[:50]:
            assert d[i] <= support_distance(ka, a[i], kb, b[i]) + 1e-9
    sep = ok & (ref > 1e-7)
    tol = 1e-9 if CYLINDER not in (ka, kb) else 1e-8   # coal's GJK on flat cylinders: up to 3e-9 at 1e-9 tolerance
    err = np.abs(d - ref)[sep]
    assert err.max() <= tol, f"max |d - coal| = {err.max():.3g} on separated pairs"
    if CYLINDER not in (ka, kb):                  # signed: the penetration depth is exact for these
        assert np.abs(d - ref)[ok].max() <= 1e-9
    # the points are on the surfaces and u is the normalised difference (outside the near-parallel band)
    pa, pb, u = out[:, 1:4], out[:, 4:7], out[:, 7:10]
    assert np.allclose(np.linalg.norm(u, axis=1), 1.0, atol=1e-12)
    exact = (method != 4) & (method != 5)    # overlap estimates of cylinder pairs: points on the surfaces, not d u apart
    if SPHERE not in (ka, kb):                    # inside the near-parallel band the points are blended
        da, db = a[:, 3:6] - a[:, :3], b[:, 3:6] - b[:, :3]
        sin = np.linalg.norm(np.cross(da, db), axis=1) / np.linalg.norm(da, axis=1) / np.linalg.norm(db, axis=1)
        exact &= sin >= 1e-2
    assert np.allclose((pb - pa)[exact], (d[:, None] * u)[exact], atol=1e-6)


def surface_distance(kind, rows, p):
    """Signed distance of the points p (n, 3) to the surfaces of n shapes of one kind (numpy, from the
    definitions: the cylinder's is the box-like max inside and the clamped (rho, z) distance outside)."""
    p0, p1, r = rows[:, :3], rows[:, 3:6], rows[:, 6]
    if kind == SPHERE:
        return np.linalg.norm(p - p0, axis=1) - r
    L = np.linalg.norm(p1 - p0, axis=1)
    e = (p1 - p0) / L[:, None]
    z = np.einsum("ij,ij->i", p - p0, e)
    if kind == CAPSULE:
        return np.linalg.norm(p - p0 - np.clip(z, 0, L)[:, None] * e, axis=1) - r
    rho = np.linalg.norm(p - p0 - z[:, None] * e, axis=1)
    inside = np.maximum.reduce([rho - r, -z, z - L])
    outside = np.hypot(np.maximum(rho - r, 0), z - np.clip(z, 0, L))
    return np.where((rho <= r) | ((0 <= z) & (z <= L)), inside, outside)


def axis_distance(a, b):
    """Distance between the axes (segments; a sphere's is its centre) of n pairs: the least of the interior
    common-normal solution (where it lies inside both) and the four end-to-segment distances."""
    P, d1, Q, d2 = a[:, :3], a[:, 3:6] - a[:, :3], b[:, :3], b[:, 3:6] - b[:, :3]

    def point_seg(x, p, d):
        dd = np.einsum("ij,ij->i", d, d)
        t = np.clip(np.einsum("ij,ij->i", x - p, d) / np.where(dd > 0, dd, 1), 0, 1)
        return np.linalg.norm(x - p - t[:, None] * d, axis=1)

    best = np.minimum.reduce([point_seg(P, Q, d2), point_seg(P + d1, Q, d2), point_seg(Q, P, d1), point_seg(Q + d2, P, d1)])
    n = np.cross(d1, d2)
    nn = np.einsum("ij,ij->i", n, n)
    w = Q - P
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.einsum("ij,ij->i", np.cross(w, d2), n) / nn
        t = np.einsum("ij,ij->i", np.cross(w, d1), n) / nn
        interior = (nn > 1e-12 * np.einsum("ij,ij->i", d1, d1) * np.einsum("ij,ij->i", d2, d2)) & (0 <= s) & (s <= 1) & (0 <= t) & (t <= 1)
        h = np.abs(np.einsum("ij,ij->i", w, n)) / np.sqrt(nn)
    return np.where(interior, np.minimum(h, best), best)


def test_points_on_surfaces():
    """The critical points lie on the surfaces (every branch, overlapping pairs included)."""
    rng = np.random.default_rng(7)
    for ka, kb in KINDS:
        a, b = random_pairs(rng, ka, kb, 3000)
        out, method = solve(ka, a, kb, b)
        for kind, rows, pts, side in ((ka, a, out[:, 1:4], "a"), (kb, b, out[:, 4:7], "b")):
            err = np.abs(surface_distance(kind, rows, pts))
            assert err.max() < 1e-9, f"{KIND_NAMES[ka]}-{KIND_NAMES[kb]}: point on {side} off by {err.max():.3g}"


def unique_points(ka, a, kb, b, method):
    """Pairs whose critical points are unique, decided from the geometry (not from our answer's stability):
    not (1) the axes meet (axis distance < 1e-9: coincident or intersecting axes, a centre on an axis;
    the direction is then any perpendicular, or +-e_a x e_b); not (2) a cylinder with a parallel axis
    (sin < 1e-3: line contact along the lateral surfaces or disk on disk); not (3) an overlap estimate of
    a cylinder pair (the deepest axis point where two faces tie, candidate directions that tie)."""
    keep = axis_distance(a, b) > 1e-9
    if CYLINDER in (ka, kb) and SPHERE not in (ka, kb):
        da, db = a[:, 3:6] - a[:, :3], b[:, 3:6] - b[:, :3]
        sin = np.linalg.norm(np.cross(da, db), axis=1) / np.linalg.norm(da, axis=1) / np.linalg.norm(db, axis=1)
        keep &= (sin > 1e-3) & (method != 4) & (method != 5)
    return keep


def test_symmetry_and_rigid_motion():
    """Distances are symmetric and invariant on every pair; so are the points where they are unique (see
    unique_points; GJK's points to 1e-5 only: it stops on the distance's duality gap, 1e-13 relative, and
    the points are then known to about its square root where the contact is nearly flat); elsewhere the
    moved answer, mapped back, is still a valid pair: on the surfaces."""
    rng = np.random.default_rng(3)
    for ka, kb in KINDS:
        a, b = random_pairs(rng, ka, kb, 2000)
        out, method = solve(ka, a, kb, b)
        rev, _ = solve(kb, b, ka, a)
        assert np.abs(out[:, 0] - rev[:, 0]).max() < 1e-9
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        q *= np.sign(np.linalg.det(q))
        t = rng.normal(size=3)
        move = lambda x: np.column_stack([x[:, :3] @ q.T + t, x[:, 3:6] @ q.T + t, x[:, 6]])
        mv, _ = solve(ka, move(a), kb, move(b))
        assert np.abs(out[:, 0] - mv[:, 0]).max() < 1e-9
        keep = unique_points(ka, a, kb, b, method)
        assert keep.sum() > 250            # many pairs checked (capsule-cylinder: most overlap, estimates)
        tol = np.where(method == 3, 1e-5, 1e-6)[keep]
        back_a, back_b = (mv[:, 1:4] - t) @ q, (mv[:, 4:7] - t) @ q
        assert np.all(np.abs(out[:, 1:4] - back_a).max(axis=1)[keep] < tol)
        assert np.all(np.abs(out[:, 4:7] - back_b).max(axis=1)[keep] < tol)
        assert np.all(np.abs(out[:, 1:4] - rev[:, 4:7]).max(axis=1)[keep] < tol)
        assert np.all(np.abs(out[:, 4:7] - rev[:, 1:4]).max(axis=1)[keep] < tol)
        assert np.abs(surface_distance(ka, a, back_a)).max() < 1e-9
        assert np.abs(surface_distance(kb, b, back_b)).max() < 1e-9


def test_continuity_across_parallel():
    """Two overlapping capsules turned through parallel: the critical point moves by O(angle)."""
    pts = []
    angles = np.concatenate([-np.logspace(-1, -12, 60), [0.0], np.logspace(-12, -1, 60)])
    for ang in angles:
        d = np.array([np.cos(ang), np.sin(ang), 0.0])
        _, pa, _ = closest(Capsule([0, 0, 0], [1, 0, 0], 0.1), Capsule([0.3, 0.5, 0.0], np.array([0.3, 0.5, 0.0]) + d, 0.1))
        pts.append(pa)
    pts = np.array(pts)
    mid = pts[len(angles) // 2]
    assert np.allclose(mid, [0.65, 0.1, 0.0], atol=1e-12)      # middle of the overlap [0.3, 1]
    step = np.linalg.norm(pts - mid, axis=1)
    assert np.all(step <= 100 * np.abs(angles) + 1e-12)   # O(angle / GEO_PARALLEL_BAND) of the length


def test_thesis_a3_counterexample():
    """THESIS-SPEC §A.6: the thesis' A-3 end-centre rule gives 6.481, the true axis distance is 5.099."""
    a = Capsule([0, 0, 0], [10, 0, 0], 0.0)
    b = Capsule([4, 1, 5], [7, 1, 8], 0.0)
    ends = min(np.linalg.norm(np.subtract(p, q)) for p in (a.p0, a.p1) for q in (b.p0, b.p1))
    assert round(ends, 3) == 6.481
    d, pa, pb = closest(a, b)
    assert abs(d - np.sqrt(26)) < 1e-12 and round(d, 3) == 5.099
    assert np.allclose(pa, [4, 0, 0]) and np.allclose(pb, [4, 1, 5])
    # as capsules of radius 2.8 (the thesis' hemispherical ends): its rule says clear (6.481 > 5.6), they collide
    assert closest(Capsule(a.p0, a.p1, 2.8), Capsule(b.p0, b.p1, 2.8))[0] < 0


def test_rim_contacts():
    """Rim contacts answered by the rim Newton (method 'rim'), against hand-computed answers: A's top rim
    (radius 0.5 at z = 1) against a horizontal cylinder's lateral surface (axis at x 0.8, z 1.4, r 0.2:
    the rim point (0.5, 0, 1) is |(0.3, 0, 0.4)| = 0.5 from the axis) and against a capsule of that axis;
    a cylinder tilted by 30 deg whose bottom rim (r 0.2 about (0, 0, 1.3)) dips to z = 1.2 over A's
    top face at x = 0.2 cos 30."""
    a = Cylinder([0, 0, 0], [0, 0, 1], 0.5)
    for b in (Cylinder([0.8, -1, 1.4], [0.8, 1, 1.4], 0.2), Capsule([0.8, -1, 1.4], [0.8, 1, 1.4], 0.2)):
        for first, second, sign in ((a, b, 1), (b, a, -1)):
            r = closest_full(first, second)
            pa, pb = (r["point_a"], r["point_b"])[::sign]
            assert r["method"] == "rim" and abs(r["distance"] - 0.3) < 1e-15
            assert np.allclose(pa, [0.5, 0, 1], atol=1e-15) and np.allclose(pb, [0.68, 0, 1.24], atol=1e-15)
            assert np.allclose(r["direction"], sign * np.array([0.6, 0, 0.8]), atol=1e-15)
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    tilted = Cylinder([0, 0, 1.3], [s, 0, 1.3 + c], 0.2)
    r = closest_full(a, tilted)
    assert r["method"] == "rim" and abs(r["distance"] - 0.2) < 1e-15
    assert np.allclose(r["point_a"], [0.2 * c, 0, 1], atol=1e-15) and np.allclose(r["point_b"], [0.2 * c, 0, 1.2], atol=1e-15)


@pytest.mark.parametrize("make,msg", [
    (lambda: Sphere([0, 0, 0], -1), "must not be negative"),
    (lambda: Capsule([0, 0, 0], [0, 0, 0], 1), "zero-length axis"),
    (lambda: Cylinder([0, 0, np.nan], [0, 0, 1], 1), "finite"),
    (lambda: Cylinder([0, 0], [0, 0, 1], 1), "3 numbers"),
    (lambda: Sphere([0, 0, 0], float("inf")), "finite"),
    (lambda: closest(Sphere([0, 0, 0], 1), "sphere"), "must be a Sphere"),
])
def test_bad_input(make, msg):
    with pytest.raises(RdmInputError, match=msg) as e:
        make()
    assert "\n" not in str(e.value)


def test_full_result():
    r = closest_full(Sphere([0, 0, 0], 1), Cylinder([3, -1, 0], [3, 1, 0], 0.5))
    assert r["method"] == "point-cylinder" and abs(r["distance"] - 1.5) < 1e-15
    assert np.allclose(r["direction"], [1, 0, 0])


def test_shape_api_is_the_arrays_api():
    """closest, closest_full and closest_many on the shape classes give closest_arrays' answer bit for bit;
    a shape keeps its own read-only copy of the caller's points."""
    rng = np.random.default_rng(7)
    make = {SPHERE: lambda r: Sphere(r[:3], r[6]), CAPSULE: lambda r: Capsule(r[:3], r[3:6], r[6]),
            CYLINDER: lambda r: Cylinder(r[:3], r[3:6], r[6])}
    for ka, kb in KINDS:
        a, b = random_pairs(rng, ka, kb, 50)
        out, method = closest_arrays(np.full(50, ka), a, np.full(50, kb), b)
        pairs = [(make[ka](ra), make[kb](rb)) for ra, rb in zip(a, b)]
        many = np.column_stack(closest_many(pairs))
        assert np.array_equal(many, out)
        for (sa, sb), o, m in zip(pairs, out, method):
            d, pa, pb = closest(sa, sb)
            full = closest_full(sa, sb)
            assert d == full["distance"] == o[0] and full["method"] == METHODS[m]
            assert np.array_equal(np.concatenate([pa, pb, full["direction"]]), o[1:])
    p = np.array([1.0, 2.0, 3.0])
    s = Capsule(p, [0, 0, 0], 1)
    p[0] = 9.0
    assert s.p0[0] == 1.0
    with pytest.raises(ValueError):
        s.p0[0] = 5.0
