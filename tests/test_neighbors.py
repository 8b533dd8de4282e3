"""Broad phase (granular.neighbors): the cell grid finds exactly the brute-force pairs.

Pairs are compared as unordered sets; the CSR layout, ownership rule and transpose are
checked separately. The cost check runs the engine's own scan loop as plain Python with
counting helpers swapped in (nothing in granular is edited), so it counts the balls the
grid actually visits and the distance tests it actually makes.
"""
import types
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granular import _vec
from granular import neighbors as nb
from granular.geometry import closest_points

RATIOS = [1.0, 1.25, 3.0, 10.0]
LAYOUTS = ["uniform", "clustered", "sparse", "line", "coincident"]


def _radii(rng, n, ratio, r_min=0.01):
    if ratio == 1.0:
        return np.full(n, r_min)
    # mostly small balls and a few large ones: the hard case for a grid sized by the median
    r = rng.uniform(r_min, r_min * ratio, size=n)
    small = rng.random(n) < 0.7
    r[small] = rng.uniform(r_min, r_min * min(ratio, 1.25), size=small.sum())
    r[0] = r_min * ratio
    r[1] = r_min
    return r


def _layout(rng, n, dim, radius, kind):
    r_mean = radius.mean()
    if kind == "uniform":        # a dense random heap (overlaps are allowed here)
        side = (n * (2 * r_mean) ** dim) ** (1.0 / dim) * 1.2
        return rng.uniform(-side / 2, side / 2, size=(n, dim))
    if kind == "clustered":      # a few tight clusters far apart
        centres = rng.uniform(-50 * r_mean, 50 * r_mean, size=(4, dim))
        which = rng.integers(0, 4, size=n)
        return centres[which] + rng.normal(scale=3 * r_mean, size=(n, dim))
    if kind == "sparse":         # a small heap and a few balls in a huge empty domain
        pos = rng.uniform(0, 10 * r_mean, size=(n, dim))
        far = rng.random(n) < 0.1
        pos[far] = rng.uniform(-1e4 * r_mean, 1e4 * r_mean, size=(far.sum(), dim))
        return pos
    if kind == "line":           # degenerate bounding box: one cell thick
        pos = np.zeros((n, dim))
        pos[:, 0] = rng.uniform(0, n * r_mean, size=n)
        return pos
    if kind == "coincident":     # many balls at the very same points
        base = rng.uniform(0, 5 * r_mean, size=(max(n // 8, 1), dim))
        return base[rng.integers(0, base.shape[0], size=n)]
    raise ValueError(kind)


def _pair_set(row_start, pair_j):
    owner = np.repeat(np.arange(row_start.shape[0] - 1), np.diff(row_start))
    return owner, np.asarray(pair_j, dtype=np.int64)


def _check_csr(pos, radius, skin, out):
    """Compare ball_pairs output with brute force; check layout, ownership, transpose."""
    row_start, pair_j, other_start, other_pair = out
    n = pos.shape[0]
    assert row_start.shape == (n + 1,) and other_start.shape == (n + 1,)
    assert row_start[0] == 0 and np.all(np.diff(row_start) >= 0)
    assert row_start[-1] == pair_j.shape[0] == other_pair.shape[0]
    owner, other = _pair_set(row_start, pair_j)
    assert np.all(other != owner), "a ball is paired with itself"
    assert np.all((other >= 0) & (other < n))
    # ownership: the larger ball, ties broken by the lower index
    r_o, r_x = radius[owner], radius[other]
    assert np.all((r_o > r_x) | ((r_o == r_x) & (owner < other))), "pair in a non-owner's row"
    # each unordered pair exactly once, and the set equals brute force
    lo, hi = np.minimum(owner, other), np.maximum(owner, other)
    keys = lo * n + hi
    assert np.unique(keys).size == keys.size, "a pair is stored twice"
    bi, bj = nb.brute_force_pairs(pos, radius, skin)
    brute = set((bi * n + bj).tolist())
    found = set(keys.tolist())
    assert found == brute, (f"missing {len(brute - found)} pairs "
                            f"(e.g. {sorted(brute - found)[:3]}), extra {len(found - brute)} "
                            f"(e.g. {sorted(found - brute)[:3]})")
    # transpose: other_pair lists, for each ball, every pair where it is the other ball
    assert other_start[0] == 0 and np.all(np.diff(other_start) >= 0)
    assert np.array_equal(np.sort(other_pair), np.arange(pair_j.shape[0])), \
        "other_pair is not a permutation of the pairs"
    for i in range(n):
        ps = other_pair[other_start[i]:other_start[i + 1]]
        assert np.all(pair_j[ps] == i)
    assert np.array_equal(np.diff(other_start), np.bincount(other, minlength=n))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("ratio", RATIOS)
@pytest.mark.parametrize("kind", LAYOUTS)
def test_ball_pairs_equal_brute_force(dim, ratio, kind):
    rng = np.random.default_rng(zlib.crc32(f"{dim}-{ratio}-{kind}".encode()))
    n = 300 if dim == 2 else 250
    radius = _radii(rng, n, ratio)
    pos = _layout(rng, n, dim, radius, kind)
    for skin in (0.0, 0.1 * radius.min(), 2.0 * radius.max()):
        out = nb.ball_pairs(pos, radius, skin)
        _check_csr(pos, radius, skin, out)


@pytest.mark.parametrize("dim", [2, 3])
@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 60),
       ratio=st.sampled_from(RATIOS), spread=st.floats(0.01, 1e3),
       skin_frac=st.floats(0.0, 3.0), offset=st.floats(-1e3, 1e3))
def test_ball_pairs_property(dim, seed, n, ratio, spread, skin_frac, offset):
    rng = np.random.default_rng(seed)
    radius = _radii(rng, n, ratio) if n >= 2 else np.array([0.01])
    pos = offset + rng.uniform(0, spread, size=(n, dim)) * (2 * radius.mean())
    skin = skin_frac * radius.min()
    _check_csr(pos, radius, skin, nb.ball_pairs(pos, radius, skin))


@pytest.mark.parametrize("dim", [2, 3])
def test_ball_pairs_explicit_cell_and_exact_touch(dim):
    """Balls exactly touching (distance == R_i + R_j, skin 0) are not pairs; any cell size works."""
    radius = np.array([0.5, 0.5, 0.25, 0.25])
    pos = np.zeros((4, dim))
    pos[1, 0] = 1.0            # touches ball 0 exactly: not a candidate (strict <)
    pos[2, 0] = 1.75 - 1e-9    # just inside reach of ball 1
    pos[3, 0] = 3.0            # alone
    for cell in (None, 0.1, 0.75, 10.0):
        out = nb.ball_pairs(pos, radius, 0.0, cell=cell)
        _check_csr(pos, radius, 0.0, out)
        owner, other = _pair_set(out[0], out[1])
        assert sorted(zip(owner.tolist(), other.tolist())) == [(1, 2)]


def test_ball_pairs_empty():
    row_start, pair_j, other_start, other_pair = nb.ball_pairs(
        np.zeros((0, 3)), np.zeros(0), 0.1)
    assert row_start.tolist() == [0] and pair_j.size == 0
    assert other_start.tolist() == [0] and other_pair.size == 0


# ----------------------------------------------------------------------------- cost
class _CountingVec:
    """granular._vec as plain Python, counting the distance tests (calls of ``dot``)."""

    def __init__(self, counts):
        self.counts = counts

    def __getattr__(self, name):
        attr = getattr(_vec, name)
        return getattr(attr, "py_func", attr)

    def dot(self, a, b):
        self.counts["dist"] += 1
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _instrumented_scan(pos, radius, skin):
    """Run ``ball_pairs`` with its scan kernels as plain Python and a counting ``V``.

    The engine's own ``_scan_pairs`` and ``_scan_range`` code runs (their Python source,
    ``prange`` as ``range``), with ``V.dot`` counting distance tests. The scan is branch
    free, so every ball looked at in a searched cell (a visit) is a distance test.
    Returns (visits, distance_tests, pairs).
    """
    counts = {"visit": 0, "dist": 0}
    vec = _CountingVec(counts)

    def plain(fn, **names):
        py = fn.py_func
        return types.FunctionType(py.__code__, dict(py.__globals__, **names), py.__name__,
                                  py.__defaults__, py.__closure__)

    scan_range = plain(nb._scan_range, V=vec)
    scan = plain(nb._scan_pairs, V=vec, prange=range, _scan_range=scan_range,
                 _bucket=nb._bucket.py_func)
    pairs_py = nb.ball_pairs
    ball_pairs = types.FunctionType(pairs_py.__code__,
                                    dict(pairs_py.__globals__, _scan_pairs=scan),
                                    "ball_pairs", pairs_py.__defaults__, pairs_py.__closure__)
    out = ball_pairs(pos, radius, skin)
    compiled = nb.ball_pairs(pos, radius, skin)
    for a, b in zip(out, compiled):                     # the Python run is the same search
        assert np.array_equal(a, b)
    assert counts["dist"] > 0, "instrumentation saw nothing"
    # one scan (a second only when a row outgrows the first guess of its length)
    scans = 1 + int(np.max(np.diff(out[0])) >= 17)
    visits = counts["dist"] // scans
    return visits, visits, int(out[1].shape[0])


def _polydisperse_packing(rng, dim, side_small, r_min=0.01, ratio=10.0):
    """A dense non-overlapping 10:1 packing: big balls (R in [ratio/2, ratio] r_min) placed at
    random first, then a near-touching lattice of small balls (R ~ r_min) filling the gaps."""
    pitch = 2 * 1.02 * r_min * 1.01
    side = side_small * pitch
    big_x = np.zeros((0, dim))
    big_r = np.zeros(0)
    vol = 0.0
    for _ in range(400):
        R = ratio * r_min if big_r.size == 0 else rng.uniform(ratio / 2, ratio) * r_min
        x = rng.uniform(0, side, size=dim)
        if np.all(np.linalg.norm(big_x - x, axis=1) >= big_r + R):
            big_x = np.vstack([big_x, x])
            big_r = np.append(big_r, R)
            vol += float(_vec.ball_volume(R, dim))
            if vol > 0.3 * side**dim:
                break
    g = np.arange(side_small) * pitch + pitch / 2
    sites = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
    r_s = rng.uniform(r_min, 1.02 * r_min, size=sites.shape[0])
    d = np.linalg.norm(sites[:, None] - big_x[None], axis=2)
    ok = np.all(d >= big_r[None] + r_s[:, None], axis=1)
    return np.concatenate([big_x, sites[ok]]), np.concatenate([big_r, r_s[ok]])


def _naive_grid_visits(pos, radius, skin):
    """Visits of a single-reach grid with cells of the largest diameter (the naive grid)."""
    dim = pos.shape[1]
    cell = 2 * radius.max() + skin
    idx = np.floor((pos - pos.min(axis=0)) / cell).astype(np.int64)
    keys, occ = np.unique(idx, axis=0, return_counts=True)
    cells = {tuple(k): c for k, c in zip(keys.tolist(), occ.tolist())}
    offsets = np.array(np.meshgrid(*[[-1, 0, 1]] * dim)).reshape(dim, -1).T
    return sum(cells.get(tuple(a + b for a, b in zip(k, o)), 0)
               for k in idx.tolist() for o in offsets.tolist())


@pytest.mark.parametrize("dim", [2, 3])
def test_cost_bound_polydisperse_10_to_1(dim):
    """With radii spread 10:1 the grid's work stays proportional to the true neighbours.

    Counted, not timed: the balls visited and the distances tested by the engine's scan
    loop. A grid sized for the largest ball (the naive fix for polydispersity) visits
    every small ball within a big diameter of every ball; the owner-reach grid must
    stay close to the number of pairs it finds.
    """
    rng = np.random.default_rng(7)
    pos, radius = _polydisperse_packing(rng, dim, 40 if dim == 2 else 12)
    n = pos.shape[0]
    assert radius.max() / radius.min() > 9.9 and n > 800
    skin = 0.1 * radius.min()
    visits, tests, pairs = _instrumented_scan(pos, radius, skin)
    bi, _ = nb.brute_force_pairs(pos, radius, skin)
    assert pairs == bi.size > n                       # as many found as brute force
    assert tests <= 20 * (pairs + n), f"{tests} distance tests for {pairs} pairs, {n} balls"
    assert visits <= 30 * (pairs + n), f"{visits} visits for {pairs} pairs, {n} balls"
    naive = _naive_grid_visits(pos, radius, skin)
    assert visits < 0.2 * naive, f"owner-reach grid visits {visits}, naive grid {naive}"


@pytest.mark.parametrize("dim", [2, 3])
def test_cost_bound_sparse_outlier(dim):
    """One ball far away must not turn the pair search quadratic.

    The grid covers the balls' bounding box with at most 8 n + 64 cells; one ball far
    from a dense heap (a ball flying off in a large model domain) grows the cells until
    the whole heap sits in one cell and every ball visits every other.
    """
    m = 20 if dim == 2 else 8
    g = np.arange(m) * 0.0205
    pos = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
    pos = np.vstack([pos, np.full((1, dim), 200.0)])      # 10^4 diameters away
    radius = np.full(pos.shape[0], 0.01)
    n = pos.shape[0]
    visits, tests, pairs = _instrumented_scan(pos, radius, 0.001)
    assert pairs == nb.brute_force_pairs(pos, radius, 0.001)[0].size
    assert visits <= 30 * (pairs + n), (
        f"{visits} visits ({visits / n:.0f} per ball) for {pairs} pairs of {n} balls: "
        "the far ball made the grid cells swallow the heap")


# ----------------------------------------------------------------------------- facets
def _facets(rng, dim, k):
    f = rng.uniform(-1.0, 1.0, size=(k, dim, dim))
    return f


def _brute_facets(pos, radius, skin, facets, facet_on):
    closest, _ = closest_points(pos, facets)
    d = np.linalg.norm(closest - pos[:, None, :], axis=2)
    reach = (radius + skin)[:, None]
    return d < reach, np.abs(d - reach)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_facet_candidates_equal_brute_force(dim, seed):
    rng = np.random.default_rng(seed)
    n, k = 200, 12
    facets = _facets(rng, dim, k)
    if dim == 3:
        facets = np.concatenate([facets, np.array(
            [[[-1, -1, 0], [1, -1, 0], [1, 1, 0]], [[-1, -1, 0], [1, 1, 0], [-1, 1, 0]]],
            dtype=float)])
    else:
        facets = np.concatenate([facets, np.array([[[-1, 0], [0, 0]], [[0, 0], [1, 0]]],
                                                  dtype=float)])
    facets = np.ascontiguousarray(facets)
    pos = rng.uniform(-1.3, 1.3, size=(n, dim))
    radius = rng.uniform(0.01, 0.1, size=n)
    facet_on = np.ones(facets.shape[0], dtype=np.bool_)
    facet_on[rng.integers(0, facets.shape[0], size=3)] = False
    for skin in (0.0, 0.02):
        wall_start, wall_facet = nb.facet_candidates(pos, radius, skin, facets, facet_on)
        assert wall_start.shape == (n + 1,) and wall_start[0] == 0
        assert wall_start[-1] == wall_facet.shape[0]
        near, margin = _brute_facets(pos, radius, skin, facets, facet_on)
        near &= facet_on[None, :]
        got = np.zeros_like(near)
        for i in range(n):
            row = wall_facet[wall_start[i]:wall_start[i + 1]]
            assert np.unique(row).size == row.size, f"ball {i} lists a facet twice"
            got[i, row] = True
        assert not np.any(got & ~facet_on[None, :]), "a disabled facet is a candidate"
        differ = (got != near) & (margin > 1e-12)
        assert not differ.any(), f"{differ.sum()} ball-facet pairs differ from brute force"


def test_facet_candidates_no_facets():
    ws, wf = nb.facet_candidates(np.zeros((3, 2)), np.ones(3), 0.1, np.zeros((0, 2, 2)),
                                 np.zeros(0, dtype=np.bool_))
    assert ws.tolist() == [0, 0, 0, 0] and wf.size == 0


# ----------------------------------------------------------------------------- history
@pytest.mark.parametrize("dim", [2, 3])
def test_carry_history_matches_pairs_by_key(dim):
    rng = np.random.default_rng(11)
    n = 150
    radius = rng.uniform(0.01, 0.03, size=n)
    pos = rng.uniform(0, 0.4, size=(n, dim))
    skin = 0.01
    old = nb.ball_pairs(pos, radius, skin)
    owner, other = _pair_set(old[0], old[1])
    hist = np.stack([owner * 1000.0 + other, -owner.astype(float)], axis=1)
    pos2 = pos + rng.normal(scale=0.01, size=pos.shape)
    new = nb.ball_pairs(pos2, radius, skin)
    new_hist = np.full((new[1].shape[0], 2), np.nan)
    nb.carry_history(old[0], old[1], hist, new[0], new[1], new_hist)
    old_keys = set(zip(owner.tolist(), other.tolist()))
    o2, x2 = _pair_set(new[0], new[1])
    assert len(set(zip(o2.tolist(), x2.tolist())) & old_keys) > 0
    for p, (i, j) in enumerate(zip(o2.tolist(), x2.tolist())):
        if (i, j) in old_keys:
            assert new_hist[p].tolist() == [i * 1000.0 + j, -float(i)]
        else:
            assert new_hist[p].tolist() == [0.0, 0.0]
