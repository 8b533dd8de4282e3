"""Clusters and their parallel bonds (granular.contact.bond) against hand results, 2D and 3D.

A bonded pair pulled apart at constant speed breaks in tension when kn v t reaches the
tensile strength, and not before; sheared, it breaks when ks v t reaches the cohesion; a
bonded beam clamped at one end bends under its weight and a tip mass as the discrete
Euler-Bernoulli beam (with the bonds' shear springs) says; a cluster dropped on a floor
breaks some bonds and its energy ledger closes.
"""
import numpy as np
import pytest

import granular as gr
from granular.contact.bond import SHEAR, TENSILE, ParallelBond
from granular.errors import InputError

R = 0.005
MODEL = gr.LinearModel(kn=1e5, fric=0.3)


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


def area(dim, r=R):
    return 2 * r if dim == 2 else np.pi * r * r


def pulled_pair(dim, velocity, bond):
    """Two bonded balls a little apart, held: the second moves at ``velocity``."""
    s = gr.Scene(dim=dim, gravity=(0.0,) * dim, domain=((-1,) * dim, (1,) * dim))
    p = np.zeros((2, dim))
    p[1, 0] = 2 * R + 1e-4
    s.add_cluster(p, R, 2500.0, bond=bond, gap=1e-3)
    s.balls.fixed[:] = True
    s.balls.vel[1] = velocity
    return gr.Simulation(s, MODEL)


def run_until_broken(sim, limit=100000):
    history = []
    while sim.bonds.intact_count and sim.steps < limit:
        history.append((sim.time, sim.bonds.normal_force[0], sim.bonds.force[0].copy()))
        sim.run(steps=1)
    return history


def test_a_bonded_pair_pulled_apart_breaks_at_its_tensile_strength(dim):
    kn, v, tensile = 1e9, 0.01, 1e5
    sim = pulled_pair(dim, np.eye(dim)[0] * v, ParallelBond(kn=kn, ks=kn, tensile=tensile,
                                                           cohesion=1e12))
    history = run_until_broken(sim)
    t_star = tensile / (kn * v)                   # sigma = kn v t = tensile
    assert sim.bonds.mode[0] == TENSILE
    assert abs(sim.bonds.broke_at[0] - t_star) <= sim.dt
    t, fn, _ = history[-1]                        # the last step it held
    assert fn == pytest.approx(-kn * area(dim) * v * t, rel=1e-9)
    assert -fn / area(dim) < tensile
    assert sim.energy()["bond_loss"] == pytest.approx(
        (tensile * area(dim)) ** 2 / (2 * kn * area(dim)), rel=2 * sim.dt / t_star)
    assert sim.bonds.broke_where[0, 0] == pytest.approx(R + 0.5 * (1e-4 + v * t_star), rel=1e-3)
    assert np.allclose(sim.bonds.force, 0.0) and sim.bonds.broken_count == 1


def test_a_bonded_pair_sheared_breaks_at_its_cohesion(dim):
    ks, v, cohesion = 1e9, 0.01, 2e5
    sim = pulled_pair(dim, np.eye(dim)[1] * v, ParallelBond(kn=1e9, ks=ks, tensile=1e12,
                                                           cohesion=cohesion))
    run_until_broken(sim)
    t_star = cohesion / (ks * v)                  # tau = ks v t = cohesion (small turn)
    assert sim.bonds.mode[0] == SHEAR
    assert sim.bonds.broke_at[0] == pytest.approx(t_star, rel=0.02)


def test_compression_strengthens_a_bond_in_shear_by_its_friction_angle():
    """tau_c = c + sigma_n tan(phi): a bond pressed first holds a larger shear."""
    times = []
    for phi in (0.0, 30.0):
        s = gr.Scene(dim=2, gravity=(0.0, 0.0), domain=((-1, -1), (1, 1)))
        s.add_cluster([[0.0, 0.0], [2 * R + 1e-4, 0.0]], R, 2500.0, gap=1e-3,
                      bond=ParallelBond(kn=1e9, ks=1e9, tensile=1e12, cohesion=2e5,
                                        friction_angle=phi))
        s.balls.fixed[:] = True
        s.balls.vel[1] = [-0.01, 0.0]             # press ...
        sim = gr.Simulation(s, MODEL)
        sim.run(time=0.002)
        sim.balls.vel[1] = [0.0, 0.01]            # ... then shear
        run_until_broken(sim)
        times.append(sim.bonds.broke_at[0] - 0.002)
    sigma_n = 1e9 * 0.01 * 0.002                  # kn v t of the press [Pa]
    expected = (2e5 + sigma_n * np.tan(np.radians(30))) / (1e9 * 0.01)
    assert times[1] > times[0]
    assert times[1] == pytest.approx(expected, rel=0.03)


def beam(dim, n_balls=11, ks_ratio=10.0, tip_density=5e4):
    s = gr.Scene(dim=dim)
    spacing = 2 * R * 1.001                       # apart: only the bonds carry the load
    p = np.zeros((n_balls, dim))
    p[:, 0] = spacing * np.arange(n_balls)
    p[:, -1] = 0.5
    density = np.full(n_balls, 500.0)
    density[-1] = tip_density
    kn = 2e10
    s.add_cluster(p, R, density, gap=0.01 * R,
                  bond=ParallelBond(kn=kn, ks=ks_ratio * kn, tensile=1e15, cohesion=1e15))
    s.balls.fixed[0] = True
    return s, kn, ks_ratio * kn, spacing


def test_a_bonded_beam_bends_as_the_discrete_euler_bernoulli_cantilever(dim):
    scene, kn, ks, spacing = beam(dim)
    sim = gr.Simulation(scene, MODEL, local_damping=0.7)
    sim.run(time=0.3)
    x, m = sim.balls.pos[:, 0], sim.balls.mass
    g = 9.81
    # hand result: each bond (at its midpoint x_k) turns by M_k / (kn I) and shears by
    # V_k / (ks A); the tip drops by the sum of turns times the lever plus the shears
    A = area(dim)
    I = 2 * R ** 3 / 3 if dim == 2 else np.pi * R ** 4 / 4
    x_k = 0.5 * (x[:-1] + x[1:])
    tip = x[-1]
    deflection = 0.0
    for k, xk in enumerate(x_k):
        beyond = slice(k + 1, None)
        moment = np.sum(m[beyond] * g * (x[beyond] - xk))
        shear = np.sum(m[beyond] * g)
        deflection += moment / (kn * I) * (tip - xk) + shear / (ks * A)
    drop = 0.5 - sim.balls.pos[-1, -1]
    assert deflection / (tip - x[0]) < 0.02      # small deflection: the linear theory holds
    assert drop == pytest.approx(deflection, rel=0.01)
    # and the continuum Euler-Bernoulli beam, tip load P: P L^3 / 3 E I with E = kn L_b
    P, L = m[-1] * g, tip - x[0]
    assert drop == pytest.approx(P * L ** 3 / (3 * kn * spacing * I), rel=0.08)
    assert sim.bonds.intact_count == len(sim.bonds) == 10


def dropped_cluster(dim):
    s = gr.Scene(dim=dim)
    s.add_wall(gr.walls.box((0.0,) * dim, (0.3,) * dim))
    g = np.arange(4) * 2 * R
    axes = [g + 0.1] * (dim - 1) + [g + 0.1]
    p = np.array(np.meshgrid(*axes, indexing="ij")).reshape(dim, -1).T
    v = np.zeros(dim)
    v[-1] = -3.0
    s.add_cluster(p, R, 2500.0, gap=0.01 * R, vel=np.tile(v, (len(p), 1)),
                  bond=ParallelBond(kn=1e10, ks=1e10, tensile=2e5, cohesion=2e5))
    return s


FLOOR_MODEL = gr.LinearModel(emod=1e7, kratio=1.0, fric=0.3, dp_nratio=0.2)


def test_a_cluster_dropped_on_a_floor_breaks_bonds_and_its_ledger_closes(dim):
    sim = gr.Simulation(dropped_cluster(dim), FLOOR_MODEL)
    n_bonds = len(sim.bonds)
    assert n_bonds == (2 * 4 * 3 if dim == 2 else 3 * 16 * 3)   # lattice neighbours
    sim.run(time=0.15)
    e = sim.energy()
    assert 0 < sim.bonds.broken_count < n_bonds
    assert e["bond_loss"] > 0
    assert abs(e["residual_relative"]) < 2e-2
    broken = ~sim.bonds.intact
    assert np.all(np.isfinite(sim.bonds.broke_at[broken]))
    assert np.all(np.isnan(sim.bonds.broke_at[~broken]))


def test_clusters_give_the_same_run_on_one_and_two_threads(dim):
    runs = []
    for threads in (1, 2):
        sim = gr.Simulation(dropped_cluster(dim), FLOOR_MODEL, threads=threads)
        sim.run(time=0.1)
        runs.append((sim.balls.pos.copy(), sim.bonds.mode.copy(), sim.bonds.broke_at.copy()))
    assert sim.bonds.broken_count > 0
    for a, b in zip(*runs):
        assert np.array_equal(a, b, equal_nan=True)


def test_bad_bonds_are_refused():
    with pytest.raises(InputError, match="kn"):
        ParallelBond(kn=-1, ks=1, tensile=1, cohesion=1)
    with pytest.raises(InputError, match="radius_factor"):
        ParallelBond(kn=1, ks=1, tensile=1, cohesion=1, radius_factor=2)
    with pytest.raises(InputError, match="friction_angle"):
        ParallelBond(kn=1, ks=1, tensile=1, cohesion=1, friction_angle=95)
    s = gr.Scene(dim=2)
    with pytest.raises(InputError, match="ParallelBond"):
        s.add_cluster([[0, 0], [0.01, 0]], R, 2500.0, bond="glue")
    with pytest.raises(InputError, match="gap"):
        s.add_cluster([[0, 0], [0.01, 0]], R, 2500.0, gap=-1.0,
                      bond=ParallelBond(kn=1, ks=1, tensile=1, cohesion=1))
