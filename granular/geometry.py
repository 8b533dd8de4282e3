"""Closest points on wall facets: segments in 2D, triangles in 3D.

A facet has ``dim`` vertices (2 for a segment, 3 for a triangle), so facet arrays are
``(n_facets, dim, dim)`` in both dimensions. The closest point of a ball centre on a facet
gives the wall contact's normal (from the centre to the point) and distance ``d`` of Eq. (2).

The feature code tells where the closest point lies: :data:`FACE` (interior), :data:`EDGE`
(on an edge, or a segment's end in 2D counts as :data:`VERTEX`), :data:`VERTEX`.
"""
import numpy as np

from . import _vec as V
from ._jit import inline, njit

FACE, EDGE, VERTEX = 0, 1, 2


@inline
def closest_on_segment(p, a, b):
    """Closest point to ``p`` on segment ``ab`` and its feature code (3-tuples)."""
    ab = V.sub(b, a)
    denom = V.dot(ab, ab)
    s = V.dot(V.sub(p, a), ab) / denom
    if s <= 0.0:
        return a, VERTEX
    if s >= 1.0:
        return b, VERTEX
    return V.add(a, V.scale(ab, s)), FACE


@inline
def closest_on_triangle(p, a, b, c):
    """Closest point to ``p`` on triangle ``abc`` and its feature code.

    Barycentric region test: the point is tested against the Voronoi regions of the three
    vertices, then the three edges; otherwise it projects into the face.
    """
    ab = V.sub(b, a)
    ac = V.sub(c, a)
    ap = V.sub(p, a)
    d1 = V.dot(ab, ap)
    d2 = V.dot(ac, ap)
    if d1 <= 0.0 and d2 <= 0.0:
        return a, VERTEX
    bp = V.sub(p, b)
    d3 = V.dot(ab, bp)
    d4 = V.dot(ac, bp)
    if d3 >= 0.0 and d4 <= d3:
        return b, VERTEX
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return V.add(a, V.scale(ab, d1 / (d1 - d3))), EDGE
    cp = V.sub(p, c)
    d5 = V.dot(ab, cp)
    d6 = V.dot(ac, cp)
    if d6 >= 0.0 and d5 <= d6:
        return c, VERTEX
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return V.add(a, V.scale(ac, d2 / (d2 - d6))), EDGE
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        bc = V.sub(c, b)
        return V.add(b, V.scale(bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)))), EDGE
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    return V.add(a, V.add(V.scale(ab, v), V.scale(ac, w))), FACE


@inline
def closest_on_facet(p, facets, f, dim):
    """Closest point to ``p`` on facet ``f`` of a ``(n, dim, dim)`` facet array."""
    a = V.load(facets[f], 0, dim)
    b = V.load(facets[f], 1, dim)
    if dim == 2:
        return closest_on_segment(p, a, b)
    c = V.load(facets[f], 2, dim)
    return closest_on_triangle(p, a, b, c)


@inline
def facet_normal(facets, f, dim):
    """Unit normal of facet ``f``: (-t2, t1) of a segment in 2D, (b-a) x (c-a) in 3D."""
    a = V.load(facets[f], 0, dim)
    b = V.load(facets[f], 1, dim)
    if dim == 2:
        t = V.sub(b, a)
        nrm = (-t[1], t[0], 0.0)
    else:
        c = V.load(facets[f], 2, dim)
        nrm = V.cross(V.sub(b, a), V.sub(c, a))
    return V.scale(nrm, 1.0 / V.norm(nrm))


@njit
def closest_points(points, facets):
    """Closest point on each facet for each point, for tests and lessons.

    Parameters
    ----------
    points : (m, dim) array [m]
    facets : (k, dim, dim) array [m]

    Returns
    -------
    closest : (m, k, dim) array [m]
    feature : (m, k) int array (FACE, EDGE or VERTEX)
    """
    m, dim = points.shape
    k = facets.shape[0]
    closest = np.empty((m, k, dim))
    feature = np.empty((m, k), dtype=np.int64)
    for i in range(m):
        p = V.load(points, i, dim)
        for f in range(k):
            q, code = closest_on_facet(p, facets, f, dim)
            closest[i, f, 0] = q[0]
            closest[i, f, 1] = q[1]
            if dim == 3:
                closest[i, f, 2] = q[2]
            feature[i, f] = code
    return closest, feature


@njit
def closest_paired(points, facets, facet_of):
    """Closest point of ``points[c]`` on facet ``facet_of[c]`` for each row ``c``: (c, dim)."""
    m, dim = points.shape
    out = np.empty((m, dim))
    for c in range(m):
        q, _ = closest_on_facet(V.load(points, c, dim), facets, facet_of[c], dim)
        out[c, 0] = q[0]
        out[c, 1] = q[1]
        if dim == 3:
            out[c, 2] = q[2]
    return out
