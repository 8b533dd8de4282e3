"""Mass properties of unions of pebbles (granular.massprops) against independent results:
hand formulas for apart pebbles, a slice-by-slice integral along the axis of collinear
pebbles (the union's slice is the widest pebble's slice there), and fine grids."""
import numpy as np
import pytest

from granular import massprops as M
from granular.errors import InputError


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


def ball_volume(r, dim):
    return np.pi * r * r if dim == 2 else 4 / 3 * np.pi * r ** 3


def slices(centres_x, radii, dim, n=400001):
    """Volume, centroid x and inertia (about the axis, and about the transverse axis
    through the centroid) of collinear balls on the x axis, by slices (trapezoid rule)."""
    lo = min(c - r for c, r in zip(centres_x, radii))
    hi = max(c + r for c, r in zip(centres_x, radii))
    x = np.linspace(lo, hi, n)
    rho = np.zeros_like(x)
    for c, r in zip(centres_x, radii):
        rho = np.maximum(rho, np.sqrt(np.clip(r * r - (x - c) ** 2, 0, None)))
    if dim == 2:
        area, across2 = 2 * rho, 2 * rho ** 3 / 3
    else:
        area, across2 = np.pi * rho ** 2, np.pi * rho ** 4 / 4
    V = np.trapezoid(area, x)
    xc = np.trapezoid(area * x, x) / V
    along2 = np.trapezoid(area * (x - xc) ** 2, x)
    if dim == 2:
        return V, xc, None, along2 + np.trapezoid(across2, x)
    return V, xc, 2 * np.trapezoid(across2, x), along2 + np.trapezoid(across2, x)


def centres_on_x(xs, dim):
    c = np.zeros((len(xs), dim))
    c[:, 0] = xs
    return c


@pytest.mark.parametrize("xs, radii", [((0.0, 1.2), (1.0, 0.7)),        # a dumbbell
                                       ((0.0, 0.5), (1.0, 1.0)),        # deep overlap
                                       ((0.0, 1.5, 3.0), (1.0, 0.8, 1.0))])  # a rod of 3
def test_overlapping_collinear_pebbles_match_the_slice_integral(dim, xs, radii):
    V, S1, S2, method = M.union_moments(centres_on_x(xs, dim), radii)
    assert method == "exact"
    mass, centroid, inertia, _ = M.mass_properties(centres_on_x(xs, dim), radii, 2.0)
    V_ref, xc_ref, I_axis, I_across = slices(xs, radii, dim)
    assert V == pytest.approx(V_ref, rel=1e-7)
    assert mass == pytest.approx(2.0 * V_ref, rel=1e-7)
    assert centroid[0] == pytest.approx(xc_ref, rel=1e-7, abs=1e-9)
    assert np.allclose(centroid[1:], 0.0, atol=1e-14)
    if dim == 2:
        assert inertia == pytest.approx(2.0 * I_across, rel=1e-6)
    else:
        assert np.allclose(inertia, 2.0 * np.diag([I_axis, I_across, I_across]), rtol=1e-6,
                           atol=1e-12)
    assert V < sum(ball_volume(r, dim) for r in radii)   # the sum counts overlaps twice


def test_apart_pebbles_are_the_sum_with_parallel_axes(dim):
    c = np.zeros((2, dim))
    c[1, -1] = 3.0
    r = np.array([1.0, 0.5])
    mass, centroid, inertia, method = M.mass_properties(c, r, 1.0)
    m = ball_volume(r, dim)
    beta = 0.5 if dim == 2 else 0.4
    zc = m[1] * 3.0 / m.sum()
    about_axis = np.sum(beta * m * r * r)
    across = about_axis + m[0] * zc ** 2 + m[1] * (3.0 - zc) ** 2
    assert method == "exact" and mass == pytest.approx(m.sum(), rel=1e-14)
    assert centroid[-1] == pytest.approx(zc, rel=1e-14)
    if dim == 2:
        assert inertia == pytest.approx(across, rel=1e-12)
    else:
        assert np.allclose(np.diag(inertia), [across, across, about_axis], rtol=1e-12)


def test_a_pebble_inside_another_adds_nothing(dim):
    c = np.zeros((2, dim))
    c[1, 0] = 0.2
    one = M.mass_properties(c[:1], [1.0], 1.0)
    both = M.mass_properties(c, [1.0, 0.5], 1.0)
    assert both[0] == pytest.approx(one[0], rel=1e-14)
    assert np.allclose(both[2], one[2], rtol=1e-14)


def test_the_exact_method_agrees_with_its_grid_and_a_rotated_clump_with_its_tensor(dim):
    """Three pebbles in an L, two overlaps, no triple: exact, and the grid of the triple
    case within 1e-3; turned by R, the tensor is R I R^T and the centroid R c."""
    c = np.zeros((3, dim))
    c[1, 0], c[2, 1] = 1.4, 1.3
    r = np.array([1.0, 0.6, 0.5])
    V, S1, S2, method = M.union_moments(c, r)
    assert method == "exact"
    Vg, S1g, S2g = M._grid_moments(c, r, M.GRID_RESOLUTION[dim])
    assert Vg == pytest.approx(V, rel=1e-3)
    assert np.allclose(S2g, S2, rtol=2e-3, atol=2e-3 * np.abs(S2).max())
    angle = 0.7
    if dim == 2:
        R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    else:
        k = np.array([1.0, 2.0, 2.0]) / 3.0
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    m0, c0, I0, _ = M.mass_properties(c, r, 1.0)
    m1, c1, I1, _ = M.mass_properties(c @ R.T, r, 1.0)
    assert m1 == pytest.approx(m0, rel=1e-12) and np.allclose(c1, R @ c0, atol=1e-12)
    assert np.allclose(I1, I0 if dim == 2 else R @ I0 @ R.T, rtol=1e-10, atol=1e-12)


def test_triple_overlaps_use_the_grid_and_converge(dim):
    c = np.array([[0.0, 0.0], [0.8, 0.0], [0.4, 0.6]])
    if dim == 3:
        c = np.column_stack([c, np.zeros(3)])
    r = np.array([0.6, 0.6, 0.6])
    coarse = M.union_moments(c, r, resolution=20 if dim == 3 else 100)
    fine = M.union_moments(c, r)
    assert fine[3] == "grid"
    # the grid's error falls with the cell: the default is within 1e-3 of a 2x finer grid
    finer = M._grid_moments(c, r, 2 * M.GRID_RESOLUTION[dim] if dim == 2 else 90)
    assert fine[0] == pytest.approx(finer[0], rel=1e-3)
    assert abs(coarse[0] - finer[0]) > abs(fine[0] - finer[0])


def test_bad_pebbles_are_refused():
    with pytest.raises(InputError, match="pebble radius"):
        M.mass_properties(np.zeros((2, 3)), [1.0, 2.0, 3.0], 1.0)
    with pytest.raises(InputError, match="> 0"):
        M.mass_properties(np.zeros((1, 3)), -1.0, 1.0)
    with pytest.raises(InputError, match="shape"):
        M.mass_properties(np.zeros((0, 3)), 1.0, 1.0)
