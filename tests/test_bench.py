"""The benchmark helpers measure what they say (the timings themselves are not tested)."""
import numpy as np
import pytest

from granular import bench, bench_accuracy


@pytest.mark.parametrize("dim", [2, 3])
def test_analytic_impacts_converge_with_the_timestep(dim):
    fine = bench_accuracy.pair_impact(dim, 0.1)
    coarse = bench_accuracy.pair_impact(dim, 0.7)
    assert abs(fine["duration"] / fine["t_c"] - 1) < 1e-3
    assert abs(fine["duration"] / fine["t_c"] - 1) < abs(coarse["duration"] / coarse["t_c"] - 1)
    assert abs(bench_accuracy.resting_overlap(dim, 0.5)) < 1e-6


def test_tiled_pile_is_the_same_packing_at_rest(dim=2):
    base = bench.settled(dim, 150)
    big = bench.tiled(base, 3)
    assert len(big.balls) == 3 * len(base.balls)
    assert np.allclose(np.sort(big.balls.radius), np.sort(np.tile(base.balls.radius, 3)))
    big.run(steps=200)
    speed = np.abs(big.balls.vel).max()
    assert speed < 0.05, f"the tiled pile moved at {speed} m/s: the copies overlap"
