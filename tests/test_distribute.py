"""The geometric packing (granular.scenes.distribute): counts, relaxation, the column."""
import numpy as np
import pytest

from granular.errors import InputError
from granular.neighbors import brute_force_pairs
from granular.scenes import collapse as C
from granular.scenes import distribute as D


@pytest.mark.parametrize("dim", [2, 3])
def test_count_fills_the_solid_fraction(dim):
    r_min, r_max = 0.004, 0.005
    n = D.count_for(0.6, 1.0, r_min, r_max, dim)
    radius = np.random.default_rng(0).uniform(r_min, r_max, 200_000)
    unit = np.pi if dim == 2 else 4.0 * np.pi / 3.0
    assert n * unit * np.mean(radius ** dim) == pytest.approx(0.6, rel=2e-3)
    assert D.count_for(0.5, 2.0, 0.01, 0.01, dim) == round(1.0 / (unit * 0.01 ** dim))


def _overlaps(pos, radius):
    i, j = brute_force_pairs(pos, radius, 0.0)
    d = np.linalg.norm(pos[i] - pos[j], axis=1)
    return (radius[i] + radius[j] - d) / np.minimum(radius[i], radius[j])


@pytest.mark.parametrize("dim", [2, 3])
def test_relaxation_leaves_no_overlap_above_the_tolerance_and_stays_in_the_box(dim):
    rng = np.random.default_rng(1)
    hi = np.array([0.1, 0.08, 0.1][:dim])
    n = D.count_for(0.5 if dim == 3 else 0.75, float(np.prod(hi)), 0.004, 0.005, dim)
    radius = rng.uniform(0.004, 0.005, n)
    pos = rng.uniform(0.0, 1.0, (n, dim)) * hi
    assert _overlaps(pos, radius).max() > 0.5                 # the random start overlaps
    pos, radius, sweeps = D.relax_overlaps(pos, radius, np.zeros(dim), hi, tolerance=1e-3)
    assert len(radius) == n                                  # below jamming: none removed
    assert sweeps > 0 and _overlaps(pos, radius).max() < 1e-3
    assert np.all(pos - radius[:, None] >= -1e-12)
    assert np.all(pos + radius[:, None] <= hi + 1e-12)


def test_a_box_overfilled_is_thinned_to_what_it_holds():
    rng = np.random.default_rng(2)
    hi = np.array([0.08, 0.08, 0.08])
    n = D.count_for(0.70, float(np.prod(hi)), 0.004, 0.005, 3)   # above random close
    pos, radius = D.distribute_column(rng, 3, hi, 0.004, 0.005, solid_fraction=0.70)
    assert len(radius) < n
    assert _overlaps(pos, radius).max() < 1e-2
    phi = np.sum(4.0 / 3.0 * np.pi * radius ** 3) / np.prod(hi)
    assert 0.55 < phi < 0.66                                  # jammed, walls included


def test_distributed_column_is_random_dense_settled_and_deterministic(tmp_path, monkeypatch):
    monkeypatch.setenv("GRANULAR_CACHE_DIR", str(tmp_path))
    kw = dict(dim=3, L=0.1, H=0.08, r_min=0.006, width=0.06, seed=3)
    pos, radius = C.pack_column(method="distribute", cache=False, **kw)
    again = C.pack_column(method="distribute", cache=False, **kw)
    np.testing.assert_array_equal(pos, again[0])
    assert np.all(pos[:, -1] + radius <= kw["H"] + 1e-2 * radius)  # the lid held the top
    # dense for a box five balls across (walls on all sides; 0.454 when written)
    assert C.column_porosity(pos, radius, 3, kw["L"], kw["H"], kw["width"]) < 0.47
    assert _overlaps(pos, radius).max() < 0.05                # settled: gravity's overlaps
    other = C.pack_column(method="distribute", cache=False, **dict(kw, seed=4))
    assert not np.allclose(other[0][:10], pos[:10])           # random: a seed of its own


def test_packing_method_is_checked():
    with pytest.raises(InputError, match="method"):
        C.pack_column(3, 0.1, 0.1, method="rain")
