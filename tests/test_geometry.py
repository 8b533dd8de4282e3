"""Closest points on wall facets (granular.geometry): property tests against independent oracles.

A ball-wall contact is measured from the facet's point closest to the ball's centre, q:
the distance of Eq. (1) is d = |q - x^{[b]}| and the overlap of Eq. (2) is U^n = R^{[b]} - d.

The oracle for a triangle projects the point onto the facet's plane (kept if it lies inside,
tested with edge functions) and otherwise takes the best of the three clamped edge
projections. It shares no code path with the engine's barycentric region test. A second,
cruder check samples the facet densely and makes sure no sample is closer than the
engine's answer.
"""
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from granular.geometry import (EDGE, FACE, VERTEX, closest_on_segment, closest_on_triangle,
                               closest_points)

SETTINGS = settings(max_examples=150, deadline=None, derandomize=False)

coord = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
point3 = st.tuples(coord, coord, coord)
point2 = st.tuples(coord, coord)


# ----------------------------------------------------------------------------- oracles
def _seg_closest(p, a, b):
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return a + t * ab, t


def _tri_closest(p, a, b, c):
    """Closest point on triangle abc (oracle): in-plane projection if inside, else edges."""
    n = np.cross(b - a, c - a)
    n = n / np.linalg.norm(n)
    q = p - np.dot(p - a, n) * n
    best, best_d = None, np.inf
    inside = all(np.dot(np.cross(v1 - v0, q - v0), n) >= 0.0
                 for v0, v1 in ((a, b), (b, c), (c, a)))
    if inside:
        best, best_d = q, np.linalg.norm(p - q)
    for v0, v1 in ((a, b), (b, c), (c, a)):
        e, _ = _seg_closest(p, v0, v1)
        d = np.linalg.norm(p - e)
        if d < best_d:
            best, best_d = e, d
    return best, best_d


def _scale(*pts):
    return 1.0 + max(float(np.abs(np.asarray(x)).max()) for x in pts)


def _tri_ok(a, b, c, rel_area=1e-3):
    """Triangle with area not tiny relative to its longest edge squared."""
    area2 = np.linalg.norm(np.cross(b - a, c - a))
    longest = max(np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c))
    return longest > 1e-3 and area2 > rel_area * longest**2


def _engine_tri(p, a, b, c):
    q, code = closest_on_triangle(tuple(map(float, p)), tuple(map(float, a)),
                                  tuple(map(float, b)), tuple(map(float, c)))
    return np.array(q), int(code)


def _engine_seg(p, a, b):
    q, code = closest_on_segment(tuple(map(float, p)), tuple(map(float, a)),
                                 tuple(map(float, b)))
    return np.array(q), int(code)


def _as3(p):
    p = np.asarray(p, dtype=float)
    return np.append(p, 0.0) if p.size == 2 else p


# ----------------------------------------------------------------------------- segments
@pytest.mark.parametrize("dim", [2, 3])
@SETTINGS
@given(data=st.data())
def test_segment_closest_point_is_on_segment_and_minimal(dim, data):
    pt = point2 if dim == 2 else point3
    p, a, b = (_as3(data.draw(pt)) for _ in range(3))
    assume(np.linalg.norm(b - a) > 1e-3)
    q, code = _engine_seg(p, a, b)
    tol = 1e-10 * _scale(p, a, b)
    ref, t = _seg_closest(p, a, b)
    # on the segment: distance from q to the segment ~ 0
    on, _ = _seg_closest(q, a, b)
    assert np.linalg.norm(q - on) <= tol
    assert np.linalg.norm(p - q) <= np.linalg.norm(p - ref) + tol
    # dense samples of the segment are never closer
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    samples = a + s * (b - a)
    assert np.linalg.norm(samples - p, axis=1).min() >= np.linalg.norm(p - q) - tol
    if dim == 2:
        assert q[2] == 0.0
    # feature code where the answer is unambiguous
    if 1e-6 < t < 1 - 1e-6:
        assert code == FACE
    elif t in (0.0, 1.0):
        assert code == VERTEX
        assert np.array_equal(q, a if t == 0.0 else b)


@pytest.mark.parametrize("where", ["inside", "before", "after"])
def test_segment_feature_codes(where):
    a, b = np.array([1.0, 2.0, 0.0]), np.array([4.0, -2.0, 0.0])
    t = {"inside": 0.3, "before": -0.5, "after": 1.7}[where]
    perp = np.array([4.0, 3.0, 0.0]) / 5.0        # unit normal of ab
    p = a + t * (b - a) + 0.7 * perp
    q, code = _engine_seg(p, a, b)
    expected = {"inside": (a + 0.3 * (b - a), FACE), "before": (a, VERTEX),
                "after": (b, VERTEX)}[where]
    np.testing.assert_allclose(q, expected[0], atol=1e-12)
    assert code == expected[1]


# ----------------------------------------------------------------------------- triangles
@SETTINGS
@given(p=point3, a=point3, b=point3, c=point3)
def test_triangle_closest_point_matches_oracle_and_is_on_facet(p, a, b, c):
    p, a, b, c = map(np.asarray, (p, a, b, c))
    assume(_tri_ok(a, b, c))
    q, code = _engine_tri(p, a, b, c)
    tol = 1e-9 * _scale(p, a, b, c)
    ref, ref_d = _tri_closest(p, a, b, c)
    assert np.all(np.isfinite(q))
    _, off = _tri_closest(q, a, b, c)              # distance from q to the triangle
    assert off <= tol, f"closest point {q} is {off:.3g} off the triangle"
    assert np.linalg.norm(p - q) <= ref_d + tol
    assert code in (FACE, EDGE, VERTEX)
    if code == VERTEX:
        assert any(np.array_equal(q, v) for v in (a, b, c))


@settings(max_examples=60, deadline=None)
@given(p=point3, a=point3, b=point3, c=point3)
def test_triangle_no_dense_sample_is_closer(p, a, b, c):
    p, a, b, c = map(np.asarray, (p, a, b, c))
    assume(_tri_ok(a, b, c))
    q, _ = _engine_tri(p, a, b, c)
    d = np.linalg.norm(p - q)
    m = 80
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    keep = i + j <= m
    u, v = (i[keep] / m)[:, None], (j[keep] / m)[:, None]
    samples = a + u * (b - a) + v * (c - a)
    assert np.linalg.norm(samples - p, axis=1).min() >= d - 1e-9 * _scale(p, a, b, c)


def _frame(a, b, c):
    n = np.cross(b - a, c - a)
    return n / np.linalg.norm(n)


def _outward(v0, v1, other, n):
    """In-plane unit normal of edge v0-v1 pointing away from the third vertex."""
    e = np.cross(v1 - v0, n)
    e /= np.linalg.norm(e)
    return e if np.dot(e, other - v0) < 0 else -e


@SETTINGS
@given(a=point3, b=point3, c=point3,
       feature=st.sampled_from(["face", "edge0", "edge1", "edge2", "vert0", "vert1", "vert2"]),
       s=st.floats(0.05, 0.95), t=st.floats(0.05, 0.95),
       h=st.floats(-3.0, 3.0), out=st.floats(0.01, 3.0))
def test_triangle_feature_code(a, b, c, feature, s, t, h, out):
    """Points built inside a known Voronoi region get the right closest point and code."""
    a, b, c = map(np.asarray, (a, b, c))
    assume(_tri_ok(a, b, c, rel_area=0.05))
    verts = [a, b, c]
    n = _frame(a, b, c)
    size = max(np.linalg.norm(b - a), np.linalg.norm(c - a), np.linalg.norm(c - b))
    if feature == "face":
        u, v = s * (1 - 0.05), t * (1 - 0.05)
        if u + v > 0.9:
            u, v = u * 0.9 / (u + v), v * 0.9 / (u + v)
        u, v = max(u, 0.05), max(v, 0.05)
        q0 = a + u * (b - a) + v * (c - a)
        p = q0 + h * size * n
        code0 = FACE
    elif feature.startswith("edge"):
        k = int(feature[-1])
        v0, v1, other = verts[k], verts[(k + 1) % 3], verts[(k + 2) % 3]
        q0 = v0 + s * (v1 - v0)
        p = q0 + h * size * n + out * size * _outward(v0, v1, other, n)
        code0 = EDGE
    else:
        k = int(feature[-1])
        v0, v1, v2 = verts[k], verts[(k + 1) % 3], verts[(k + 2) % 3]
        m1 = _outward(v0, v1, v2, n)
        m2 = _outward(v0, v2, v1, n)
        d = s * m1 + (1 - s) * m2                  # strictly inside the vertex's normal cone
        q0 = v0
        p = v0 + h * size * n + out * size * d
        code0 = VERTEX
    q, code = _engine_tri(p, a, b, c)
    np.testing.assert_allclose(q, q0, atol=1e-8 * _scale(p, a, b, c))
    assert code == code0, f"feature {feature}: got code {code}, expected {code0}"


@SETTINGS
@given(p=point3, a=point3, b=point3, t=st.floats(-0.5, 1.5),
       eps=st.sampled_from([1e-3, 1e-5, 1e-7, 1e-9]), sign=st.sampled_from([1.0, -1.0]))
def test_thin_triangles(p, a, b, t, eps, sign):
    """Needle and sliver triangles: the answer stays on the facet and no worse than the oracle."""
    p, a, b = map(np.asarray, (p, a, b))
    ab = b - a
    L = np.linalg.norm(ab)
    assume(L > 1e-2)
    perp = np.cross(ab, [0.3, -0.7, 0.64])
    assume(np.linalg.norm(perp) > 1e-3 * L)
    perp = perp / np.linalg.norm(perp)
    c = a + t * ab + sign * eps * L * perp
    q, code = _engine_tri(p, a, b, c)
    assert np.all(np.isfinite(q)), f"non-finite closest point {q} (code {code})"
    ref, ref_d = _tri_closest(p, a, b, c)
    tol = 1e-8 * _scale(p, a, b, c)
    _, off = _tri_closest(q, a, b, c)
    assert off <= tol, f"closest point {q} is {off:.3g} off the thin triangle"
    assert np.linalg.norm(p - q) <= ref_d + tol


# ----------------------------------------------------------------------------- array API
@pytest.mark.parametrize("dim", [2, 3])
def test_closest_points_matches_scalar_functions(dim):
    rng = np.random.default_rng(3)
    points = rng.uniform(-2, 2, size=(40, dim))
    facets = rng.uniform(-1, 1, size=(7, dim, dim))
    closest, feature = closest_points(points, facets)
    assert closest.shape == (40, 7, dim) and feature.shape == (40, 7)
    for i in range(40):
        for f in range(7):
            p = _as3(points[i])
            vs = [_as3(v) for v in facets[f]]
            if dim == 2:
                q, code = _engine_seg(p, *vs)
                ref, _ = _seg_closest(p, *vs)
            else:
                q, code = _engine_tri(p, *vs)
                ref, _ = _tri_closest(p, *vs)
            np.testing.assert_array_equal(closest[i, f], q[:dim])
            assert feature[i, f] == code
            np.testing.assert_allclose(closest[i, f], ref[:dim], atol=1e-9)
