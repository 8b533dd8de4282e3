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
from ._jit import inline, njit, pjit, prange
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
    lo, hi = _bounds(pos)
    counts = np.floor((hi - lo) / cell).astype(np.int64) + 1
    while np.prod(counts.astype(float)) > MAX_KEY:
        cell *= 2.0
        counts = np.floor((hi - lo) / cell).astype(np.int64) + 1
    if dim == 2:
        counts = np.array([counts[0], counts[1], 1])
    return lo, cell, counts


@njit
def _bounds(pos):
    """The lowest and highest coordinate on each axis (one pass; numpy's reductions along
    axis 0 of an (n, dim) array cost 30 times more)."""
    n, dim = pos.shape
    lo = np.full(dim, np.inf)
    hi = np.full(dim, -np.inf)
    for i in range(n):
        for k in range(dim):
            lo[k] = min(lo[k], pos[i, k])
            hi[k] = max(hi[k], pos[i, k])
    return lo, hi


@njit
def _bucket(key, bits):
    """The bucket of a cell key: the key itself on a dense grid (``bits < 0``), else its
    Fibonacci hash into ``2**bits`` buckets."""
    if bits < 0:
        return np.int64(key)
    h = np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)
    return np.int64(h >> np.uint64(64 - bits))


#: A grid with at most this many cells per ball is stored whole (one bucket per cell, no
#: hashing and no key checks); a sparser one is hashed into about 2 n buckets.
DENSE_CELLS_PER_BALL = 4


def _bucket_bits(n, counts=None):
    """-1 (a dense grid) when the grid has few enough cells, else the hash's bits."""
    if counts is not None and float(np.prod(counts.astype(float))) <= \
            DENSE_CELLS_PER_BALL * n + 64:
        return -1
    return max(int(np.ceil(np.log2(2 * n + 2))), 1)


@njit
def _bin_balls(pos, radius, lo, cell, counts, bits):
    """Counting sort of balls into cell buckets: ``(cell_of, bucket_start, balls, at,
    sorted_r, sorted_key)``.

    ``cell_of`` is each ball's linear cell key; ``balls[bucket_start[b]:bucket_start[b+1]]``
    are the balls of bucket b in index order, and ``at``/``sorted_r``/``sorted_key`` their
    positions, radii and cell keys in that order, so a scan of a cell reads memory in
    sequence. A hashed bucket may hold several cells: its scan skips balls whose key is not
    the cell it looks for.
    """
    n, dim = pos.shape
    nbucket = counts[0] * counts[1] * counts[2] if bits < 0 else 1 << bits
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
    at = np.empty((n, dim))
    sorted_r = np.empty(n)
    sorted_key = np.empty(n, dtype=np.int64)
    for i in range(n):
        b = _bucket(cell_of[i], bits)
        q = fill[b]
        balls[q] = i
        for k in range(dim):
            at[q, k] = pos[i, k]
        sorted_r[q] = radius[i]
        sorted_key[q] = cell_of[i]
        fill[b] += 1
    return cell_of, start, balls, at, sorted_r, sorted_key


@inline
def _scan_range(i, ball, q_range, grid, skin, found, found_i, dim):
    """Add to ball i's row the balls it owns within reach in ``grid`` slots
    ``q_range = (q0, q1, key)``: a run of whole cells (``key < 0``) or one hashed bucket,
    of which only the balls of cell ``key`` count. ``ball`` = (x_i, r_i). Returns the
    new length of the row.

    Branch-free: every ball looked at is written to the row's next slot, which only
    advances when the ball is a pair (about one in ten is), so the loop never guesses.
    """
    _, _, _, _, _, cell_balls, at, sorted_r, sorted_key = grid
    x_i, r_i = ball
    q0, q1, key = q_range
    last = found.shape[1] - 1
    for q in range(q0, q1):
        j = cell_balls[q]
        r_j = sorted_r[q]
        d = V.sub(V.load(at, q, dim), x_i)
        reach = r_i + r_j + skin
        owned = (r_i > r_j) | ((r_i == r_j) & (i < j))
        near = V.dot(d, d) < reach * reach
        same_cell = (key < 0) | (sorted_key[q] == key)
        found[i, min(found_i, last)] = j
        found_i += owned & near & same_cell
    return found_i


@pjit
def _scan_pairs(pos, radius, skin, grid, found, count):
    """The pairs owned by each ball: ``found[i, :count[i]]`` (complete when
    ``count[i] < found.shape[1]``; ``count[i]`` is the true number).

    ``grid`` = (cell, counts, bits) and the arrays of :func:`_bin_balls`. Balls are taken
    in cell order (neighbours in turn search the same cells, which stay in cache); on a
    dense grid the cells of a row along x are one run of the sorted balls, scanned in one
    loop.
    """
    cell, counts, bits, cell_of, cell_start, cell_balls, _, _, _ = grid
    n, dim = pos.shape
    for s in prange(n):
        i = cell_balls[s]
        c = cell_of[i]
        cx = c % counts[0]
        cy = (c // counts[0]) % counts[1]
        cz = c // (counts[0] * counts[1])
        r_i = radius[i]
        reach = int(math.ceil((2.0 * r_i + skin) / cell))
        rz = reach if dim == 3 else 0
        ball = (V.load(pos, i, dim), r_i)
        x0 = max(cx - reach, 0)
        x1 = min(cx + reach, counts[0] - 1)
        found_i = 0
        for z in range(max(cz - rz, 0), min(cz + rz, counts[2] - 1) + 1):
            for y in range(max(cy - reach, 0), min(cy + reach, counts[1] - 1) + 1):
                row = counts[0] * (y + counts[1] * z)
                if bits < 0:                                 # dense: one run of cells
                    found_i = _scan_range(i, ball, (cell_start[row + x0],
                                                    cell_start[row + x1 + 1], -1),
                                          grid, skin, found, found_i, dim)
                    continue
                for x in range(x0, x1 + 1):
                    b = _bucket(row + x, bits)
                    found_i = _scan_range(i, ball, (cell_start[b], cell_start[b + 1],
                                                    row + x),
                                          grid, skin, found, found_i, dim)
        count[i] = found_i


@pjit
def _compact(found, row_start, pair_j):
    """The rows of ``found`` one after another: the CSR pair list."""
    n = row_start.shape[0] - 1
    for i in prange(n):
        for k in range(row_start[i + 1] - row_start[i]):
            pair_j[row_start[i] + k] = found[i, k]


@njit
def transpose(n, pair_j):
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


def ball_pairs(pos, radius, skin, cell=None, capacity=16):
    """Candidate ball-ball pairs within ``R_i + R_j + skin``, as a CSR half list.

    Parameters
    ----------
    pos : (n, dim) array [m]
    radius : (n,) array [m]
    skin : float [m]
    cell : float, optional
        Cell edge [m]; default :func:`cell_size_for`.
    capacity : int
        Pairs per ball the one scan makes room for (a guess, e.g. the last build's
        longest row); a ball that owns more makes a second scan with room for all.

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
    bits = _bucket_bits(n, counts)
    grid = (cell, counts, bits) + _bin_balls(pos, radius, lo, cell, counts, bits)
    row_start, pair_j = _rows(lambda found, count: _scan_pairs(pos, radius, skin, grid,
                                                                 found, count), n, capacity)
    other_start, other_pair = transpose(n, pair_j)
    return row_start, pair_j, other_start, other_pair


@pjit
def _scan_facets(pos, radius, skin, walls, found, count):
    """The facet candidates of each ball: ``found[i, :count[i]]`` (as :func:`_scan_pairs`);
    ``walls`` = (facets, facet_on, box_lo, box_hi), the boxes bounding each facet: a ball
    farther than its reach outside a facet's box is not tested."""
    facets, facet_on, box_lo, box_hi = walls
    n, dim = pos.shape
    last = found.shape[1] - 1
    for i in prange(n):
        x = V.load(pos, i, dim)
        reach = radius[i] + skin
        found_i = 0
        for f in range(facets.shape[0]):
            outside = not facet_on[f]
            for k in range(dim):
                outside |= (x[k] < box_lo[f, k] - reach) | (x[k] > box_hi[f, k] + reach)
            if outside:
                continue
            q, _ = closest_on_facet(x, facets, f, dim)
            d = V.sub(q, x)
            found[i, min(found_i, last)] = f
            found_i += V.dot(d, d) < reach * reach
        count[i] = found_i


def facet_candidates(pos, radius, skin, facets, facet_on, capacity=4):
    """Candidate ball-facet pairs within ``R + skin``: ``(wall_start, wall_facet)`` CSR.

    Every ball is tested against the bounding box of every active facet, and only the
    facets whose box it reaches get the exact test (cost n x facets per rebuild, fine for
    boxes and baffles; large meshes would want facets binned into the grid). ``capacity``
    is as for :func:`ball_pairs`.
    """
    n = pos.shape[0]
    if facets.shape[0] == 0 or n == 0:
        return np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int32)
    walls = (facets, facet_on, facets.min(axis=1), facets.max(axis=1))
    return _rows(lambda found, count: _scan_facets(pos, radius, skin, walls, found, count),
                 n, capacity)


def _rows(scan, n, capacity):
    """CSR rows from a scan that fills ``found[i, :count[i]]`` (with room for
    ``capacity`` per row, and a second scan when a row needs more)."""
    count = np.empty(n, dtype=np.int64)
    # one spare column: the branch-free scans write each ball they look at to the slot
    # after the row's last pair, and that slot must never be a pair's
    found = np.empty((n, max(int(capacity), 1) + 1), dtype=np.int32)
    scan(found, count)
    most = int(count.max()) if n else 0
    if most >= found.shape[1]:                          # room for the longest row
        found = np.empty((n, most + 1), dtype=np.int32)
        scan(found, count)
    row_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(count, out=row_start[1:])
    out = np.empty(row_start[-1], dtype=np.int32)
    _compact(found, row_start, out)
    return row_start, out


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
