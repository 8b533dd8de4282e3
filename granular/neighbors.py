"""Broad phase: a cell grid with a Verlet skin, pair lists in CSR form, history carried over.

Candidate pairs are all ball pairs closer than ``R_i + R_j + skin`` and all ball-facet pairs
closer than ``R + skin``. They are rebuilt only when some ball has moved more than half the
skin since the last build (:class:`granular.cycle.Simulation` decides when).

Pairs are stored once (a half list) in the row of their *owner*: the larger ball, ties
broken by the lower index. The owner's search reach is ``2 R_owner + skin``, so each ball
only searches as far as its own size needs: with radii spread 10:1 the small balls search
their neighbouring cells and only the large ones look further. Cost stays proportional to
the true number of neighbours instead of growing with the largest ball.

Arrays (n balls, p pairs, c ball-facet candidates)::

    row_start (n+1,) int64   pairs of ball i are row_start[i]:row_start[i+1]
    pair_j    (p,)   int32   the other ball of each pair
    other_start (n+1,), other_pair (p,)   the transpose: pairs in which ball i is the other
    wall_start (n+1,), wall_facet (c,)    facet candidates of each ball
"""
import math

import numpy as np

from . import _vec as V
from ._jit import njit, pjit, prange
from .geometry import closest_on_facet

#: Cells per axis are capped so that linear cell keys fit in an int64.
MAX_KEY = 2**62


def cell_size_for(radius, skin):
    """Default cell edge [m]: the largest diameter plus the skin, so every ball searches
    only its 3^dim neighbouring cells; for radii spread more than 2:1, the median
    diameter plus the skin, so that small balls do not scan cells sized for large ones."""
    r_max = float(np.max(radius))
    r_med = float(np.median(radius))
    return 2.0 * (r_max if r_max <= 2.0 * r_med else r_med) + skin


def grid_shape(pos, cell):
    """Origin, cell edge and cells per axis for the balls' bounding box.

    The grid is virtual: only occupied cells are stored (hashed into about 2 n buckets),
    so a huge, mostly empty bounding box (one ball far from the rest) costs nothing and
    the cells keep their size.
    """
    n, dim = pos.shape
    lo = pos.min(axis=0)
    hi = pos.max(axis=0)
    counts = np.floor((hi - lo) / cell).astype(np.int64) + 1
    while np.prod(counts.astype(float)) > MAX_KEY:
        cell *= 2.0
        counts = np.floor((hi - lo) / cell).astype(np.int64) + 1
    if dim == 2:
        counts = np.array([counts[0], counts[1], 1])
    return lo, cell, counts


@njit
def _bucket(key, bits):
    """Fibonacci hash of a cell key into ``2**bits`` buckets."""
    h = np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)
    return np.int64(h >> np.uint64(64 - bits))


def _bucket_bits(n):
    return max(int(np.ceil(np.log2(2 * n + 2))), 1)


@njit
def _bin_balls(pos, lo, cell, counts, bits):
    """Counting sort of balls into hashed cell buckets: (cell_of_ball, bucket_start, balls).

    ``cell_of`` is each ball's linear cell key; a bucket may hold several cells, so a scan
    of a bucket skips balls whose key is not the cell it looks for.
    """
    n, dim = pos.shape
    nbucket = 1 << bits
    cell_of = np.empty(n, dtype=np.int64)
    start = np.zeros(nbucket + 1, dtype=np.int64)
    for i in range(n):
        ix = min(int((pos[i, 0] - lo[0]) / cell), counts[0] - 1)
        iy = min(int((pos[i, 1] - lo[1]) / cell), counts[1] - 1)
        iz = 0
        if dim == 3:
            iz = min(int((pos[i, 2] - lo[2]) / cell), counts[2] - 1)
        c = ix + counts[0] * (iy + counts[1] * iz)
        cell_of[i] = c
        start[_bucket(c, bits) + 1] += 1
    for b in range(nbucket):
        start[b + 1] += start[b]
    fill = start[:-1].copy()
    balls = np.empty(n, dtype=np.int64)
    for i in range(n):
        b = _bucket(cell_of[i], bits)
        balls[fill[b]] = i
        fill[b] += 1
    return cell_of, start, balls


@njit
def _owns(i, j, radius):
    return radius[i] > radius[j] or (radius[i] == radius[j] and i < j)


@pjit
def _scan_pairs(pos, radius, skin, grid, row_start, pair_j, fill):
    """Count (fill=False) or write (fill=True) the pairs owned by each ball.

    ``grid`` = (cell, counts, bits, cell_of, cell_start, cell_balls) of :func:`_bin_balls`.
    """
    cell, counts, bits, cell_of, cell_start, cell_balls = grid
    n, dim = pos.shape
    for i in prange(n):
        c = cell_of[i]
        cx = c % counts[0]
        cy = (c // counts[0]) % counts[1]
        cz = c // (counts[0] * counts[1])
        reach = int(math.ceil((2.0 * radius[i] + skin) / cell))
        rz = reach if dim == 3 else 0
        found = 0
        out = row_start[i]
        xi = V.load(pos, i, dim)
        for z in range(max(cz - rz, 0), min(cz + rz, counts[2] - 1) + 1):
            for y in range(max(cy - reach, 0), min(cy + reach, counts[1] - 1) + 1):
                for x in range(max(cx - reach, 0), min(cx + reach, counts[0] - 1) + 1):
                    cc = x + counts[0] * (y + counts[1] * z)
                    b = _bucket(cc, bits)
                    for q in range(cell_start[b], cell_start[b + 1]):
                        j = cell_balls[q]
                        if cell_of[j] != cc:                 # another cell, same bucket
                            continue
                        if j == i or not _owns(i, j, radius):
                            continue
                        d = V.sub(V.load(pos, j, dim), xi)
                        reach_ij = radius[i] + radius[j] + skin
                        if V.dot(d, d) < reach_ij * reach_ij:
                            if fill:
                                pair_j[out + found] = j
                            found += 1
        if not fill:
            row_start[i + 1] = found


@njit
def _transpose(n, pair_j):
    """For each ball, the pairs in which it is the *other* ball (a counting sort)."""
    start = np.zeros(n + 1, dtype=np.int64)
    for p in range(pair_j.shape[0]):
        start[pair_j[p] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    pairs = np.empty(pair_j.shape[0], dtype=np.int32)
    for p in range(pair_j.shape[0]):
        j = pair_j[p]
        pairs[fill[j]] = p
        fill[j] += 1
    return start, pairs


def ball_pairs(pos, radius, skin, cell=None):
    """Candidate ball-ball pairs within ``R_i + R_j + skin``, as a CSR half list.

    Parameters
    ----------
    pos : (n, dim) array [m]
    radius : (n,) array [m]
    skin : float [m]
    cell : float, optional
        Cell edge [m]; default :func:`cell_size_for`.

    Returns
    -------
    row_start : (n+1,) int64, pair_j : (p,) int32, other_start : (n+1,) int64,
    other_pair : (p,) int32
    """
    n = pos.shape[0]
    if cell is None:
        cell = cell_size_for(radius, skin) if n else 1.0
    if n == 0:
        z = np.zeros(1, dtype=np.int64)
        e = np.zeros(0, dtype=np.int32)
        return z, e, z.copy(), e.copy()
    lo, cell, counts = grid_shape(pos, cell)
    bits = _bucket_bits(n)
    cell_of, cell_start, cell_balls = _bin_balls(pos, lo, cell, counts, bits)
    row_start = np.zeros(n + 1, dtype=np.int64)
    dummy = np.zeros(0, dtype=np.int32)
    grid = (cell, counts, bits, cell_of, cell_start, cell_balls)
    _scan_pairs(pos, radius, skin, grid, row_start, dummy, False)
    np.cumsum(row_start, out=row_start)
    pair_j = np.empty(row_start[-1], dtype=np.int32)
    _scan_pairs(pos, radius, skin, grid, row_start, pair_j, True)
    other_start, other_pair = _transpose(n, pair_j)
    return row_start, pair_j, other_start, other_pair


@pjit
def _scan_facets(pos, radius, skin, facets, facet_on, row_start, facet_of, fill):
    n, dim = pos.shape
    for i in prange(n):
        x = V.load(pos, i, dim)
        reach = radius[i] + skin
        found = 0
        out = row_start[i]
        for f in range(facets.shape[0]):
            if not facet_on[f]:
                continue
            q, _ = closest_on_facet(x, facets, f, dim)
            d = V.sub(q, x)
            if V.dot(d, d) < reach * reach:
                if fill:
                    facet_of[out + found] = f
                found += 1
        if not fill:
            row_start[i + 1] = found


def facet_candidates(pos, radius, skin, facets, facet_on):
    """Candidate ball-facet pairs within ``R + skin``: ``(wall_start, wall_facet)`` CSR.

    Every ball is tested against every active facet (cost n x facets per rebuild, fine for
    boxes and baffles; large meshes would want facets binned into the grid).
    """
    n = pos.shape[0]
    row_start = np.zeros(n + 1, dtype=np.int64)
    dummy = np.zeros(0, dtype=np.int32)
    if facets.shape[0] == 0 or n == 0:
        return row_start, dummy
    _scan_facets(pos, radius, skin, facets, facet_on, row_start, dummy, False)
    np.cumsum(row_start, out=row_start)
    facet_of = np.empty(row_start[-1], dtype=np.int32)
    _scan_facets(pos, radius, skin, facets, facet_on, row_start, facet_of, True)
    return row_start, facet_of


@pjit
def carry_history(old_start, old_other, old_hist, new_start, new_other, new_hist):
    """Copy each pair's history rows from the old list to the new one, matched by key.

    A pair is the key (row i, other j); rows are short, so a linear scan of the old row
    finds the match. Pairs that are new start with zero history.
    """
    n = new_start.shape[0] - 1
    width = new_hist.shape[1]
    for i in prange(n):
        for p in range(new_start[i], new_start[i + 1]):
            j = new_other[p]
            for k in range(width):
                new_hist[p, k] = 0.0
            if i + 1 < old_start.shape[0]:
                for q in range(old_start[i], old_start[i + 1]):
                    if old_other[q] == j:
                        for k in range(width):
                            new_hist[p, k] = old_hist[q, k]
                        break


@njit
def brute_force_pairs(pos, radius, skin):
    """All pairs (i < j) within ``R_i + R_j + skin``, by checking every pair (for tests)."""
    n, dim = pos.shape
    out_i = []
    out_j = []
    for i in range(n):
        xi = V.load(pos, i, dim)
        for j in range(i + 1, n):
            d = V.sub(V.load(pos, j, dim), xi)
            r = radius[i] + radius[j] + skin
            if V.dot(d, d) < r * r:
                out_i.append(i)
                out_j.append(j)
    return np.array(out_i, dtype=np.int64), np.array(out_j, dtype=np.int64)


class UpdateNeighbours:
    """The neighbour stage of the cycle: rebuild the candidate lists when some ball may
    have used up half the skin since the last build (two balls closing by the whole
    skin), or a wall moved far enough, or the walls changed.

    Attributes
    ----------
    skin : float [m]
    moved : float [m]
        The largest displacement of a ball since the last build (set by the drift).
    stale : bool
        Set when the walls change (a removal): the next cycle rebuilds.
    pos_at_build : (n, dim) [m]
    rebuilds : int
    """

    def __init__(self, skin):
        self.skin = skin
        self.moved = 0.0
        self.stale = False
        self.pos_at_build = None
        self.rebuilds = 0

    def due(self, wall_moved):
        """True when the lists must be rebuilt before the next forces."""
        return (2.0 * self.moved > self.skin or self.moved + wall_moved > self.skin
                or self.stale)

    def rebuild(self, balls, ball_contacts, facet_contacts, walls):
        """New candidates for both kinds of contact, history carried over."""
        ball_contacts.rebuild(balls.pos, balls.radius, self.skin)
        facet_contacts.rebuild(balls.pos, balls.radius, self.skin, walls.facets,
                               walls.facet_on)
        self.pos_at_build = balls.pos.copy()
        self.moved = 0.0
        walls.moved = 0.0
        self.stale = False
        self.rebuilds += 1
