"""A dense random packing built geometrically: balls distributed at random, overlaps relaxed.

This is how PFC builds a specimen (``ball distribute`` and a short relaxation) instead of
pouring it: the balls of the target count are placed at random centres in the box, their
radii start at a fraction of the final ones and grow while every overlap is pushed apart
(:func:`relax_overlaps`, a Gauss-Seidel sweep over the contacts). No time is integrated,
so nothing has to fall: the result is a random, isotropic packing that fills the box to
its top, ready for a short settle under gravity (:func:`granular.scenes.collapse.pack_column`).

Growing the radii from small is the Lubachevsky-Stillinger idea without the event-driven
dynamics: at each size the balls are pushed apart before they grow again, so no ball is
ever trapped deep inside another.
"""
import math

import numpy as np

from .. import _vec as V
from .._jit import njit
from .._vec import ball_volume
from ..neighbors import ball_pairs


#: Over-relaxation of the sweeps: each overlap is pushed apart by this much more than half.
PUSH = 1.5


def count_for(solid_fraction, volume, r_min, r_max, dim):
    """Balls of radii uniform in [r_min, r_max] whose volumes fill ``solid_fraction`` of
    ``volume`` (m^3 in 3D, m^2 in 2D): the mean ball volume is the mean of r^dim."""
    k = dim + 1
    mean_power = (r_max ** k - r_min ** k) / (k * (r_max - r_min)) if r_max > r_min \
        else r_min ** dim
    return int(round(solid_fraction * volume / (float(ball_volume(1.0, dim)) * mean_power)))


def _full_neighbours(n, row_start, pair_j):
    """Both directions of the half list as one CSR list: (start, neighbour)."""
    owner = np.repeat(np.arange(n, dtype=np.int32), np.diff(row_start))
    first = np.concatenate([owner, pair_j])
    second = np.concatenate([pair_j, owner])
    order = np.argsort(first, kind="stable")
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(first, minlength=n), out=start[1:])
    return start, second[order]


@njit
def _sweep(pos, radius, scale, start, neighbour, box, push):
    """One Gauss-Seidel pass: each ball in turn moves by ``push`` x half of each of its
    overlaps (the other ball takes the other half when its turn comes; ``push`` > 1
    over-relaxes), then back inside the box ``box = (lo, hi, built)``. Returns the largest
    overlap seen, as a fraction of the smaller radius, and the largest distance of a ball
    from its place in ``built`` (where the lists were built)."""
    lo, hi, built = box
    n, dim = pos.shape
    worst = 0.0
    moved = 0.0
    for i in range(n):
        x = V.load(pos, i, dim)
        shift = V.ZERO
        r_i = scale * radius[i]
        for q in range(start[i], start[i + 1]):
            j = neighbour[q]
            d = V.sub(x, V.load(pos, j, dim))
            reach = r_i + scale * radius[j]
            dist2 = V.dot(d, d)
            if dist2 >= reach * reach:
                continue
            dist = math.sqrt(dist2)
            overlap = reach - dist
            worst = max(worst, overlap / min(r_i, scale * radius[j]))
            if dist > 0.0:
                shift = V.add(shift, V.scale(d, 0.5 * push * overlap / dist))
            else:                                  # coincident centres: split along x
                if j < i:
                    shift = V.add(shift, (0.5 * overlap, 0.0, 0.0))
        for k in range(dim):
            pos[i, k] = min(max(x[k] + shift[k], lo[k] + r_i), hi[k] - r_i)
            moved = max(moved, abs(pos[i, k] - built[i, k]))
    return worst, moved


def _grow(pos, radius, lo, hi, start_scale, growth, skin):
    """Grow the radii from ``start_scale`` to full size, relaxing each size until its worst
    overlap is below 5 % (at most 50 sweeps). Returns the sweeps run."""
    scale = start_scale
    sweeps = 0
    while scale < 1.0:
        start, neighbour = _neighbours(pos, scale * radius, skin)
        box = (lo, hi, pos.copy())
        for _ in range(50):
            sweeps += 1
            if _sweep(pos, radius, scale, start, neighbour, box, PUSH)[0] < 0.05:
                break
        scale = min(1.0, scale + growth)
    return sweeps


def _neighbours(pos, radius, skin):
    row_start, pair_j, _, _ = ball_pairs(pos, radius, skin)
    return _full_neighbours(len(radius), row_start, pair_j)


def _overlap_sums(pos, radius, start, neighbour):
    """Each ball's summed overlap with its neighbours [m]."""
    owner = np.repeat(np.arange(len(radius)), np.diff(start))
    d = np.linalg.norm(pos[owner] - pos[neighbour], axis=1)
    return np.bincount(owner, np.maximum(radius[owner] + radius[neighbour] - d, 0.0),
                       minlength=len(radius))


def relax_overlaps(pos, radius, lo, hi, start_scale=0.6, growth=0.01, tolerance=2e-3,
                   batch=1e-3, max_rounds=400):
    """Push the balls apart until no overlap exceeds ``tolerance`` x the smaller radius,
    keeping them inside the box [lo, hi]; returns ``(pos, radius, sweeps)`` of the balls
    kept (``pos`` is relaxed in place first).

    The radii first grow from ``start_scale`` to full size (:func:`_grow`). Then rounds of
    100 sweeps run; a round that does not lower the mean summed overlap by 2 % means the
    balls are jammed: the balls with the largest summed overlap are taken out (a quarter
    of the excess the overlaps imply, at least the ``batch`` fraction) and the rest relax
    into the holes. So the count adapts to what the box holds when
    jammed, walls included, and the packing ends as dense as the relaxation can make it.
    """
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    skin = 0.5 * float(radius.min())
    sweeps = _grow(pos, radius, lo, hi, start_scale, growth, skin)
    previous = np.inf
    for _ in range(max_rounds):
        worst, start, neighbour = _sweeps(pos, radius, lo, hi, skin, tolerance, 100)
        sweeps += 100
        if worst < tolerance:
            return pos, radius, sweeps
        sums = _overlap_sums(pos, radius, start, neighbour)
        mean = float(np.mean(sums))
        if mean > 0.98 * previous:                       # jammed: thin out
            # the excess volume fraction is about a quarter of the summed overlap per
            # radius (about six contacts, strain delta / 2R each, three axes): take a
            # quarter of that, so that the thinning never overshoots
            excess = 0.06 * mean / float(np.mean(radius))
            count = max(1, int(max(batch, excess) * len(radius)))
            keep = np.ones(len(radius), dtype=bool)
            keep[np.argsort(-sums, kind="stable")[:count]] = False
            pos, radius = pos[keep].copy(), radius[keep]
            mean = np.inf
        previous = mean
    raise RuntimeError(f"relax_overlaps: overlaps still {worst:.3g} x R after "
                       f"{max_rounds} rounds")


def _sweeps(pos, radius, lo, hi, skin, tolerance, count):
    """Up to ``count`` sweeps at full size, the neighbour lists rebuilt whenever a ball
    has moved half the skin; returns (worst overlap ratio, the last lists)."""
    done = 0
    while True:
        start, neighbour = _neighbours(pos, radius, skin)
        box = (lo, hi, pos.copy())
        while done < count:
            worst, moved = _sweep(pos, radius, 1.0, start, neighbour, box, PUSH)
            done += 1
            if worst < tolerance:
                return worst, start, neighbour
            if 2.0 * moved > skin:
                break
        if done >= count:
            return worst, start, neighbour


def distribute_column(rng, dim, extent, r_min, r_max, solid_fraction=None, tolerance=1e-2):
    """A dense random packing of balls with radii [m] uniform in [r_min, r_max] filling
    the box [0, extent] (extent: (L, H) or (L, W, H) [m]): balls at random centres, as
    many as fill ``solid_fraction`` (default a little above random close packing, so
    the relaxation jams and thins them), relaxed by :func:`relax_overlaps` until no
    overlap exceeds ``tolerance`` x R (the settle under gravity that follows takes up
    what is left: its own overlaps are a few 0.1 % of R).
    Returns ``(pos, radius)``."""
    hi = np.asarray(extent, dtype=float)
    phi = (0.86 if dim == 2 else 0.645) if solid_fraction is None else solid_fraction
    n = count_for(phi, float(np.prod(hi)), r_min, r_max, dim)
    radius = rng.uniform(r_min, r_max, size=n)
    pos = rng.uniform(0.0, 1.0, size=(n, dim)) * hi
    order = np.lexsort(tuple(np.floor(pos / (2.0 * r_max)).T))   # by cell, x fastest:
    pos, radius = pos[order], radius[order]      # neighbours near in memory, sweeps fast
    pos, radius, _ = relax_overlaps(pos, radius, np.zeros(dim), hi, tolerance=tolerance)
    return pos, radius


__all__ = ["count_for", "relax_overlaps", "distribute_column"]
