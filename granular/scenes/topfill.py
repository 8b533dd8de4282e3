"""Filling the pockets of a packing's rough top: balls dropped straight down.

A settled packing trimmed at a height H (every ball's top below H) keeps a rough top
layer with gaps about as big as a ball; it holds only about half the sand of a bulk layer.
:func:`drop_positions` drops candidate balls (random positions and radii) one after
another onto the packing and keeps those that come to rest, at first touch, with their top
below ``top``; the caller then lets them settle into the pockets and trims again.
"""
import math

import numpy as np

from .._jit import njit


@njit
def drop_positions(pos, radius, cand_xy, cand_r, lo, hi, top, band):
    """Rest positions of candidates dropped vertically onto the balls (and the floor).

    ``pos`` (n, dim) and ``radius`` (n,) are the packing; ``cand_xy`` (m, dim - 1) the
    horizontal positions and ``cand_r`` (m,) the radii of the candidates, tried in order;
    ``lo``/``hi`` (dim - 1,) the side walls; only balls with a top above ``band`` are
    tested. A candidate is kept when its top at first touch is at most ``top``, and later
    candidates land on it. Returns the kept ``(pos, radius)``.
    """
    dim = pos.shape[1]
    n = pos.shape[0]
    m = cand_xy.shape[0]
    px = np.empty((n + m, dim))
    pr = np.empty(n + m)
    count = 0
    for i in range(n):
        if pos[i, dim - 1] + radius[i] > band:
            px[count] = pos[i]
            pr[count] = radius[i]
            count += 1
    first_new = count
    for c in range(m):
        r = cand_r[c]
        inside = True
        for a in range(dim - 1):
            if cand_xy[c, a] < lo[a] + r or cand_xy[c, a] > hi[a] - r:
                inside = False
        if not inside:
            continue
        z = r                                              # the floor
        for q in range(count):
            s2 = 0.0
            for a in range(dim - 1):
                d = cand_xy[c, a] - px[q, a]
                s2 += d * d
            reach = r + pr[q]
            if s2 < reach * reach:
                z = max(z, px[q, dim - 1] + math.sqrt(reach * reach - s2))
        if z + r <= top:
            for a in range(dim - 1):
                px[count, a] = cand_xy[c, a]
            px[count, dim - 1] = z
            pr[count] = r
            count += 1
    return px[first_new:count].copy(), pr[first_new:count].copy()


def candidates(rng, count, lo, hi, r_min, r_max):
    """``count`` random horizontal positions in [lo, hi] and radii in [r_min, r_max]."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    xy = rng.uniform(lo, hi, size=(count, lo.size))
    return xy, rng.uniform(r_min, r_max, size=count)


__all__ = ["drop_positions", "candidates"]
