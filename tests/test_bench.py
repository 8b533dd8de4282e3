"""The benchmark helpers measure what they say (the timings themselves are not tested)."""
import numpy as np
import pytest

from granular.tools import bench, bench_accuracy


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


def test_kernel_profile_times_the_simulations_own_kernel():
    """benchmarks/kernel_profile.py calls the contact kernel with the Simulation's own
    arrays: the same call gives the forces the Simulation computes; every variant runs."""
    import importlib.util
    import pathlib

    from granular import LinearModel
    from granular.contact.forces import ball_ball_kernel
    path = pathlib.Path(__file__).parents[1] / "benchmarks" / "kernel_profile.py"
    spec = importlib.util.spec_from_file_location("kernel_profile", path)
    kp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(kp)
    model = LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.45, rr_fric=0.5)
    sim = bench.clone(bench.settled(3, 150), model=model)
    sim.run(steps=20)
    args = kp.kernel_args(sim)
    ball_ball_kernel(3, True, True, True)(*args)
    sim.contact_forces()
    pairs = sim.ball_contacts.arrays
    assert np.abs(pairs.own_force).max() > 0
    assert np.array_equal(args[1].own_force, pairs.own_force)
    assert np.array_equal(args[1].history, pairs.history)
    for _label, variant, rotation in kp.variants(model):
        assert kp.time_kernel(sim, variant, rotation, 1) > 0


def test_adopt_packing_puts_a_saved_packing_where_the_case_finds_it(tmp_path, monkeypatch):
    """benchmarks/adopt_packing.py: the case's scene is built from the saved balls, and a
    packing of the wrong dimension is refused."""
    import importlib.util
    import pathlib

    from granular.scenes import collapse as C
    monkeypatch.setenv("GRANULAR_CACHE_DIR", str(tmp_path))
    path = pathlib.Path(__file__).parents[1] / "benchmarks" / "adopt_packing.py"
    spec = importlib.util.spec_from_file_location("adopt_packing", path)
    ap = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ap)
    rng = np.random.default_rng(0)
    pos = rng.uniform(0.01, 0.19, size=(40, 2))
    radius = rng.uniform(0.008, 0.01, size=40)
    saved = tmp_path / "saved.npz"
    np.savez(saved, pos=pos, radius=radius)
    ap.main(["1", "2", "2", "0", str(saved)])
    scene, info = C.column_scene(case=1, dim=2, scale=2.0)
    assert info["particles"] == 40
    assert np.array_equal(scene.balls.pos, pos)
    with pytest.raises(SystemExit, match="expected"):
        ap.main(["1", "3", "2", "0", str(saved)])


def test_small_bench_kernels_are_the_cycles_own_calls():
    """``granular bench --small``: one cycle's kernels called in a row advance the main job
    exactly as one cycle does (same state after), so the 'kernels alone' figure times the
    cycle's own work; the report gives both figures."""
    from granular.tools import bench_small
    a = bench_small.main_job()
    b = bench_small.main_job()
    a.run(steps=1)                                  # the rebuild after the withdrawal
    b.run(steps=1)
    rebuilds = a.rebuilds
    a.run(steps=1)
    bench_small._kernels_once(b)
    assert a.rebuilds == rebuilds                   # (a cycle without a rebuild)
    assert np.array_equal(a.balls.pos, b.balls.pos)
    assert np.array_equal(a.balls.vel, b.balls.vel)
    lines = []
    out = bench_small.run_small(steps=20, repeats=1, echo=lines.append)
    assert out["balls"] == len(a.balls) and out["cycle_ns"] > 0 and out["kernels_ns"] > 0
    assert any("LAMMPS" in line for line in lines)


def test_full_collapse_report_takes_the_speed_ratio_per_core_count():
    """--vs-liggghts --full: the ratio is LIGGGHTS's wall time over granular's (above 1:
    granular faster), the median over the seeds of each core count."""
    from granular.tools import bench_liggghts
    deposit = dict(particles=10, height_mm=1.0, length_mm=2.0, angle_deg=3.0, sim_time_s=1.0)
    rows = [(seed, p, dict(deposit, wall_s=w), deposit, lw, 10)
            for seed, p, w, lw in [(0, 1, 100.0, 150.0), (1, 1, 100.0, 110.0),
                                   (2, 1, 100.0, 130.0), (0, 2, 50.0, 40.0)]]
    lines = []
    bench_liggghts._echo_deposits(rows, [1, 2], lines.append)
    assert any(line.startswith("  1 core(s): granular 1.30 x") for line in lines), lines
    assert any(line.startswith("  2 core(s): granular 0.80 x") for line in lines), lines


def test_small_bench_kernels_alone_keep_the_run_sound():
    """Many cycles of kernels alone rebuild the neighbour lists when due, as the cycle
    does: the run stays sound and equal to the cycle's."""
    from granular.tools import bench_small
    a = bench_small.main_job()
    b = bench_small.main_job()
    a.run(steps=400)
    for _ in range(400):
        bench_small._kernels_once(b)
    assert b.rebuilds == a.rebuilds > 2
    assert np.array_equal(a.balls.pos, b.balls.pos)
