"""Mass properties of a union of overlapping balls: volume, centroid, inertia tensor.

PFC gives a clump the mass, centroid and inertia tensor of the *union* of its pebbles: the
sum of the pebbles' properties counts every overlap twice. This module computes the union:

* **Pairwise overlaps only** (no three pebbles share a point, the usual case of dumbbells,
  rods and triangles of pebbles): inclusion-exclusion, union = sum of the pebbles minus the
  lens of each overlapping pair. A lens is two caps, each a solid of revolution about the
  line of centres; their volume, first and second moments are 1D integrals, evaluated by
  Gauss-Legendre quadrature in the polar angle (x = R cos theta), where every integrand is a
  trigonometric polynomial: the result is exact to round-off (about 1e-15 relative).
* **Triple overlaps**: the union is sampled on a grid of cubes (squares in 2D), cell edge
  ``min(radius) / resolution``; the error falls as about (1/resolution)^2 and is 1e-4 to 1e-3
  of the volume and inertia at the default ``resolution`` (measured in tests/test_massprops.py
  against the exact case).

2D (discs of unit thickness, PFC2D): "volume" is the area x 1 m, the inertia is the polar
moment about the out-of-plane axis. All values are per unit density: multiply by rho.
"""
import itertools

import numpy as np

from .errors import InputError

#: Gauss-Legendre points of the cap integrals (trigonometric integrands: exact to round-off).
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(24)
#: Cells per smallest radius of the grid used for triple overlaps.
GRID_RESOLUTION = {2: 400, 3: 60}


def union_moments(centres, radii, resolution=None):
    """Volume V, first moment S1 = int r dV and second moment S2 = int r r^T dV of the
    union of balls (about the origin; per unit density, 2D per metre of thickness).

    Returns ``(V, S1 (dim,), S2 (dim, dim), method)`` with ``method`` 'exact' or 'grid'.
    """
    centres, radii = _checked(centres, radii)
    dim = centres.shape[1]
    keep = _not_contained(centres, radii)
    c, r = centres[keep], radii[keep]
    pairs = _overlapping_pairs(c, r)
    if _has_triple(pairs, len(r)):
        return _grid_moments(c, r, resolution or GRID_RESOLUTION[dim]) + ("grid",)
    V, S1, S2 = 0.0, np.zeros(dim), np.zeros((dim, dim))
    for ci, ri in zip(c, r):
        v = _ball_volume(ri, dim)
        V += v
        S1 += v * ci
        S2 += v * ri * ri / (dim + 2) * np.eye(dim) + v * np.outer(ci, ci)
    for i, j in pairs:
        for piece in _lens(c[i], r[i], c[j], r[j]):
            V -= piece[0]
            S1 -= piece[1]
            S2 -= piece[2]
    return V, S1, S2, "exact"


def mass_properties(centres, radii, density, resolution=None):
    """Mass [kg], centroid [m] and inertia tensor about the centroid [kg m^2] of the union.

    The tensor is (dim, dim)... in 3D the full (3, 3) tensor; in 2D the scalar polar moment
    about the out-of-plane axis (discs of unit thickness). Also returns the method used.
    """
    V, S1, S2, method = union_moments(centres, radii, resolution)
    dim = len(S1)
    centroid = S1 / V
    about = S2 - V * np.outer(centroid, centroid)        # second moment about the centroid
    if dim == 2:
        inertia = density * float(np.trace(about))
    else:
        inertia = density * (np.trace(about) * np.eye(3) - about)
    return density * V, centroid, inertia, method


def _checked(centres, radii):
    c = np.asarray(centres, dtype=float)
    if c.ndim != 2 or c.shape[1] not in (2, 3) or c.shape[0] == 0:
        raise InputError(f"clump: pebble positions must have shape (n, 2) or (n, 3) with "
                         f"n >= 1; got {c.shape}.")
    r = np.asarray(radii, dtype=float)
    r = np.full(c.shape[0], float(r)) if r.ndim == 0 else r
    if r.shape != (c.shape[0],):
        raise InputError(f"clump: pebble radius must be a number or {c.shape[0]} numbers "
                         f"(one per pebble); got shape {r.shape}.")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r)) and np.all(r > 0)):
        raise InputError("clump: pebble positions must be finite and pebble radii finite "
                         "and > 0 [m].")
    return c, r


def _ball_volume(r, dim):
    return np.pi * r * r if dim == 2 else 4.0 / 3.0 * np.pi * r ** 3


def _not_contained(c, r):
    """Pebbles not inside another (a contained pebble adds nothing to the union)."""
    keep = np.ones(len(r), dtype=bool)
    for i, j in itertools.permutations(range(len(r)), 2):
        if keep[j] and np.linalg.norm(c[i] - c[j]) + r[i] <= r[j] and (r[i] < r[j] or i > j):
            keep[i] = False
    return keep


def _overlapping_pairs(c, r):
    return [(i, j) for i, j in itertools.combinations(range(len(r)), 2)
            if np.linalg.norm(c[i] - c[j]) < r[i] + r[j]]


def _has_triple(pairs, n):
    """Whether three pebbles overlap pairwise (their triple intersection may be non-empty)."""
    near = [set() for _ in range(n)]
    for i, j in pairs:
        near[i].add(j)
        near[j].add(i)
    return any(near[i] & near[j] for i, j in pairs)


def _lens(ci, ri, cj, rj):
    """The two caps of the lens of balls i and j, each as (V, S1, S2) about the origin."""
    axis = cj - ci
    d = float(np.linalg.norm(axis))
    u = axis / d
    a = (d * d + ri * ri - rj * rj) / (2.0 * d)         # plane of intersection, from c_i
    return [_cap(ci, ri, u, a), _cap(cj, rj, -u, d - a)]


def _cap(centre, radius, u, h):
    """The cap of a ball beyond the plane at distance ``h`` from its centre along ``u``:
    (V, S1, S2) about the origin, from the 1D integrals over slices normal to ``u``."""
    dim = len(centre)
    theta0 = np.arccos(np.clip(h / radius, -1.0, 1.0))
    t = 0.5 * theta0 * (_NODES + 1.0)
    w = 0.5 * theta0 * _WEIGHTS * radius * np.sin(t)   # dx = R sin(theta) dtheta
    x = radius * np.cos(t)                             # along u from the centre
    rho = radius * np.sin(t)                           # slice radius (half-width in 2D)
    if dim == 2:
        area, transverse = 2.0 * rho, 2.0 * rho ** 3 / 3.0
    else:
        area, transverse = np.pi * rho ** 2, np.pi * rho ** 4 / 4.0
    V = float(np.sum(w * area))
    along = float(np.sum(w * area * x))                # int x dV
    along2 = float(np.sum(w * area * x * x))           # int x^2 dV
    across2 = float(np.sum(w * transverse))            # int y^2 dV, per transverse axis
    uu = np.outer(u, u)
    S1_c = along * u                                   # about the ball's centre
    S2_c = along2 * uu + across2 * (np.eye(dim) - uu)
    S2 = S2_c + np.outer(centre, S1_c) + np.outer(S1_c, centre) + V * np.outer(centre, centre)
    return V, S1_c + V * centre, S2


def _grid_moments(c, r, resolution):
    """(V, S1, S2) of the union sampled at the centres of cubic cells (squares in 2D)."""
    dim = c.shape[1]
    h = r.min() / resolution
    lo, hi = (c - r[:, None]).min(axis=0), (c + r[:, None]).max(axis=0)
    axes = [lo[k] + h * (np.arange(int(np.ceil((hi[k] - lo[k]) / h))) + 0.5)
            for k in range(dim)]
    V, S1, S2 = 0.0, np.zeros(dim), np.zeros((dim, dim))
    cell = h ** dim
    for x0 in axes[0]:                                 # one slab at a time: bounded memory
        grid = np.stack(np.meshgrid(*([np.array([x0])] + axes[1:]), indexing="ij"),
                        axis=-1).reshape(-1, dim)
        inside = np.zeros(len(grid), dtype=bool)
        for ci, ri in zip(c, r):
            inside |= np.sum((grid - ci) ** 2, axis=1) <= ri * ri
        p = grid[inside]
        V += cell * len(p)
        S1 += cell * p.sum(axis=0)
        S2 += cell * p.T @ p
    return V, S1, S2


__all__ = ["union_moments", "mass_properties", "GRID_RESOLUTION"]
