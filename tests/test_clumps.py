"""Clumps (granular.clumps, granular.rigid) against analytic results, in 2D and 3D.

A clump of one pebble is a ball; a free asymmetric body keeps its angular momentum and
energy and tumbles about its intermediate axis only; a clump at rest carries its weight;
a sled of pebbles slides down at g (sin - mu cos); the energy ledger closes with clumps;
a clump leaves the domain whole; bad input is refused.
"""
import pathlib
import sys

import numpy as np
import pytest

import granular as gr
from granular.errors import InputError

MODEL = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.3)


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


def box_scene(dim, gravity=None):
    s = gr.Scene(dim=dim, gravity=gravity)
    s.add_wall(gr.walls.box((0.0,) * dim, (0.2,) * dim))
    return s


def lattice(dim, n_layer=5, heights=(0.12, 0.16)):
    g = np.linspace(0.03, 0.17, n_layer)
    axes = [g] * (dim - 1) + [np.array(heights)]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(dim, -1).T


def with_one_body(dim, as_clump):
    """Balls in a box, and one body that is a ball or a one-pebble clump."""
    s = box_scene(dim)
    rng = np.random.default_rng(1)
    p = lattice(dim)
    s.add_balls(p, 0.008, 2500.0, vel=rng.normal(0, 0.3, (len(p), dim)))
    centre = np.full(dim, 0.1)
    centre[-1] = 0.05
    v = np.zeros(dim)
    v[0] = 0.5
    w = 3.0 if dim == 2 else np.array([1.0, 2.0, 3.0])
    if as_clump:
        s.add_clump([centre], 0.012, 2500.0, vel=v, omega=w)
    else:
        s.add_balls([centre], 0.012, 2500.0, vel=[v], omega=[w] if dim == 2 else [w])
    return s


def test_a_clump_of_one_pebble_is_a_ball(dim):
    runs = []
    for as_clump in (False, True):
        sim = gr.Simulation(with_one_body(dim, as_clump), MODEL)
        sim.run(steps=1500)
        runs.append(sim)
    ball, clump = runs
    assert clump.dt == ball.dt                              # the same critical timestep
    assert len(ball.contacts.ball_ball) + len(ball.contacts.ball_facet) > 0
    scale = np.abs(ball.balls.vel).max()
    assert np.allclose(clump.balls.pos, ball.balls.pos, rtol=0, atol=1e-12)
    assert np.allclose(clump.balls.vel, ball.balls.vel, rtol=0, atol=1e-10 * scale)
    assert np.allclose(clump.balls.omega, ball.balls.omega, rtol=0, atol=1e-8)
    assert np.allclose(clump.clumps.pos[0], ball.balls.pos[-1], atol=1e-12)
    e_ball, e_clump = ball.energy(), clump.energy()
    for key in ("kinetic", "rotational", "gravity", "strain"):
        assert e_clump[key] == pytest.approx(e_ball[key], rel=1e-9, abs=1e-15)


L_SHAPE = (np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.012, 0.0]]),
           np.array([0.01, 0.008, 0.006]))


def free_body(axis, spin=50.0, tilt=1e-3, dt=2e-4):
    """An asymmetric three-pebble clump in empty space spinning about principal axis
    ``axis`` (0: smallest moment), tilted slightly towards the next axis."""
    template = gr.ClumpTemplate(*L_SHAPE)
    moments, axes = np.linalg.eigh(template.inertia)
    w = spin * (axes[:, axis] + tilt * axes[:, (axis + 1) % 3])
    s = gr.Scene(dim=3, gravity=(0.0, 0.0, 0.0), domain=((-1,) * 3, (1,) * 3))
    s.add_clumps(template, [[0.0, 0.0, 0.0]], orientation=[1.0, 0, 0, 0], density=2500.0,
                 omega=w)
    return gr.Simulation(s, MODEL, dt=dt, force_dt=True), moments


@pytest.mark.parametrize("axis", [0, 1, 2], ids=["minor", "intermediate", "major"])
def test_a_free_tumbling_clump_keeps_momentum_and_energy_and_only_the_middle_axis_flips(axis):
    sim, moments = free_body(axis)
    c = sim.clumps
    assert len(set(np.round(moments / moments.max(), 6))) == 3      # asymmetric
    L0 = c.inertia[0] @ c.omega[0]
    E0 = 0.5 * c.omega[0] @ L0
    worst_L, worst_E, alignment = 0.0, 0.0, 1.0
    for _ in range(100):                                  # 20,000 steps: 16 turns
        sim.run(steps=200)
        L = c.inertia[0] @ c.omega[0]
        worst_L = max(worst_L, np.linalg.norm(L - L0) / np.linalg.norm(L0))
        worst_E = max(worst_E, abs(0.5 * c.omega[0] @ L / E0 - 1.0))
        body_axis = np.linalg.eigh(c.inertia[0])[1][:, axis]
        alignment = min(alignment, abs(body_axis @ L) / np.linalg.norm(L))
    assert worst_L < 1e-12                               # exact, up to round-off
    assert worst_E < 1e-5                                # bounded O(dt^2)
    assert np.isclose(np.linalg.norm(c.orientation[0]), 1.0, atol=1e-12)
    if axis == 1:
        assert alignment < 0.5                           # the tennis-racket flip
    else:
        assert alignment > 0.999
    assert sim.energy()["residual_relative"] == pytest.approx(0.0, abs=1e-5)


def test_the_free_rotation_is_second_order():
    """The energy error of the intermediate-axis tumble falls by ~4 as dt halves."""
    errors = []
    for dt in (4e-4, 2e-4):
        sim, _ = free_body(1, dt=dt)
        c = sim.clumps
        E0 = 0.5 * c.omega[0] @ (c.inertia[0] @ c.omega[0])
        worst = 0.0
        for _ in range(100):
            sim.run(time=0.008)
            worst = max(worst, abs(0.5 * c.omega[0] @ (c.inertia[0] @ c.omega[0]) / E0 - 1))
        errors.append(worst)
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_a_2d_clump_turns_at_its_spin_and_its_pebbles_follow():
    s = gr.Scene(dim=2, gravity=(0.0, 0.0), domain=((-1, -1), (1, 1)))
    s.add_clump([[0.0, 0.0], [0.015, 0.0]], [0.01, 0.008], 2500.0, omega=4.0)
    sim = gr.Simulation(s, MODEL)
    c = sim.clumps
    start = sim.balls.pos.copy() - c.pos[0]
    sim.run(steps=2000)
    angle = 4.0 * sim.time
    assert c.orientation[0] == pytest.approx(np.angle(np.exp(1j * angle)), abs=1e-10)
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    assert np.allclose(sim.balls.pos - c.pos[0], start @ R.T, atol=1e-12)
    assert np.array_equal(c.pebble_pos, sim.balls.pos) and list(c.pebble_clump) == [0, 0]
    assert np.allclose(sim.balls.omega, 4.0) and np.allclose(c.omega, 4.0)
    r = sim.balls.pos - c.pos[0]
    assert np.allclose(sim.balls.vel, 4.0 * np.column_stack([-r[:, 1], r[:, 0]]), atol=1e-12)


def dumbbell(dim, x=0.1, gap=0.012, r=0.008):
    p = np.zeros((2, dim))
    p[:, 0] = [x - gap / 2, x + gap / 2]
    p[:, -1] = r * 0.999
    return p, r


def test_a_clump_at_rest_on_the_floor_carries_its_weight(dim):
    s = box_scene(dim)
    p, r = dumbbell(dim)
    if dim == 3:
        p[:, 1] = 0.1
    s.add_clump(p, r, 2500.0)
    sim = gr.Simulation(s, MODEL, local_damping=0.7)
    sim.run(time=0.3)
    c = sim.clumps
    weight = c.mass[0] * 9.81
    floor = sim.wall_forces()[0]
    assert floor[-1] == pytest.approx(-weight, rel=1e-6)
    assert np.allclose(floor[:-1], 0.0, atol=1e-9 * weight)
    assert np.linalg.norm(c.vel[0]) < 1e-6
    # its two pebbles share the weight equally (symmetric) and no contact is inside it
    assert not len(sim.contacts.ball_ball)


def test_a_sled_of_pebbles_slides_down_at_g_sin_minus_mu_cos(dim):
    theta, mu = np.radians(30.0), 0.35
    g = np.zeros(dim)
    g[0], g[-1] = 9.81 * np.sin(theta), -9.81 * np.cos(theta)
    s = gr.Scene(dim=dim, gravity=g, domain=((-0.1,) * dim, (2.0,) + (0.2,) * (dim - 1)))
    s.add_wall(gr.walls.box((-0.05,) + (0.0,) * (dim - 1), (1.9,) + (0.15,) * (dim - 1)))
    p, r = dumbbell(dim, x=0.05)
    if dim == 3:
        p[:, 1] = 0.05
    s.add_clump(p, r, 2500.0)
    model = gr.LinearModel(emod=1e6, kratio=1.0, fric=mu, dp_nratio=0.5)
    sim = gr.Simulation(s, model)
    sim.run(time=0.05)                                   # settle onto the floor, start
    v0, t0 = sim.clumps.vel[0, 0], sim.time
    sim.run(time=0.1)
    a = (sim.clumps.vel[0, 0] - v0) / (sim.time - t0)
    expected = 9.81 * (np.sin(theta) - mu * np.cos(theta))
    assert a == pytest.approx(expected, rel=0.02)
    assert abs(sim.clumps.omega[0] if dim == 2 else np.linalg.norm(sim.clumps.omega[0])) < 0.5


def incline(dim, theta, model):
    """A dumbbell lying along an incline of angle theta (gravity turned, the floor flat)."""
    g = np.zeros(dim)
    g[0], g[-1] = 9.81 * np.sin(theta), -9.81 * np.cos(theta)
    s = gr.Scene(dim=dim, gravity=g, domain=((-0.1,) * dim, (0.4,) * dim))
    s.add_wall(gr.walls.box((-0.05,) * (dim - 1) + (0.0,), (0.3,) * dim))
    p, r = dumbbell(dim, x=0.1)
    s.add_clump(p, r, 2500.0)
    return gr.Simulation(s, model, local_damping=0.7)


def test_a_clump_at_rest_on_an_incline_is_held_by_friction(dim):
    """tan(theta) < mu: the dumbbell stays; the floor carries its whole weight, m g cos
    along the normal and m g sin along the slope (the friction that holds it): the force
    on the floor is m g."""
    theta = np.radians(20.0)
    sim = incline(dim, theta, gr.LinearModel(emod=1e6, kratio=1.0, fric=0.5, dp_nratio=0.3))
    sim.run(time=0.1)
    x_start = sim.clumps.pos[0].copy()
    sim.run(time=0.4)
    weight = sim.clumps.mass[0] * 9.81
    floor = sim.wall_forces()[0]
    assert floor[-1] == pytest.approx(-weight * np.cos(theta), rel=1e-6)
    assert floor[0] == pytest.approx(weight * np.sin(theta), rel=1e-6)
    assert np.linalg.norm(sim.clumps.pos[0] - x_start) < 1e-7       # no creep
    assert np.linalg.norm(sim.clumps.vel[0]) < 1e-6


def rocking_time(phi, phi_start, m, inertia, arm, r, g=9.81, points=32):
    """Hand result: the time a dumbbell takes to fall from tilt phi_start to phi, pivoting
    on its lower pebble, which rolls on the floor without slipping.

    The lower pebble's centre is at (x0 - r phi, r); the centroid is ``arm`` from it
    along the axis at angle phi. Energy: 1/2 J(phi) phi'^2 = m g arm (sin phi_start -
    sin phi), with J = m (r^2 + 2 r arm sin phi + arm^2) + I. With phi = phi_start - u^2
    the integrand of t = -int dphi / phi' is smooth: Gauss-Legendre in u.
    """
    u, w = np.polynomial.legendre.leggauss(points)
    top = np.sqrt(phi_start - phi)
    u = 0.5 * top * (u + 1.0)
    a = phi_start - u * u
    J = m * (r * r + 2.0 * r * arm * np.sin(a) + arm * arm) + inertia
    drop = (np.sin(phi_start) - np.sin(a)) / np.maximum(u * u, 1e-300)
    drop = np.where(u > 0, drop, np.cos(phi_start))
    return 0.5 * top * np.sum(w * 2.0 / np.sqrt(2.0 * m * g * arm * drop / J))


def test_a_tilted_dumbbell_rocks_down_on_its_lower_pebble_as_by_hand(dim):
    """Released at 30 degrees on one pebble, the dumbbell pivots on it, rolling without
    slip (high friction, stiff contact): its tilt against time is the energy integral of
    :func:`rocking_time`, until the raised pebble lands."""
    r, gap, phi_start = 0.008, 0.012, np.radians(30.0)
    s = gr.Scene(dim=dim, domain=((-0.1,) * dim, (0.3,) * dim))
    s.add_wall(gr.walls.box((-0.05,) * (dim - 1) + (0.0,), (0.25,) * dim))
    p = np.zeros((2, dim))
    p[:, 0] = [0.1, 0.1 + gap * np.cos(phi_start)]
    p[:, -1] = [r, r + gap * np.sin(phi_start)]
    if dim == 3:
        p[:, 1] = 0.1
    s.add_clump(p, r, 2500.0)
    sim = gr.Simulation(s, gr.LinearModel(emod=3e8, kratio=1.0, fric=5.0, dp_nratio=0.0))
    c = sim.clumps
    m, arm = c.mass[0], gap / 2
    inertia = c.inertia[0] if dim == 2 else c.inertia[0][1, 1]
    for phi in np.radians([25.0, 15.0, 5.0]):
        t = rocking_time(phi, phi_start, m, inertia, arm, r)
        sim.run(time=t - sim.time)
        axis = sim.balls.pos[1] - sim.balls.pos[0]
        tilt = np.arctan2(axis[-1], axis[0])
        assert np.degrees(tilt) == pytest.approx(np.degrees(phi), abs=0.02)
    # the lower pebble rolled: its centre moved by -r (phi_start - phi), no slip
    assert sim.balls.pos[0, 0] - 0.1 == pytest.approx(r * (phi_start - tilt), rel=1e-3)


def test_the_ledger_closes_with_clumps_falling_in_a_box(dim):
    s = box_scene(dim)
    template = gr.ClumpTemplate(*dumbbell(dim, x=0.0, gap=0.01, r=0.007))
    centres = lattice(dim, n_layer=4, heights=(0.05, 0.09, 0.13))
    s.add_clumps(template, centres, density=2500.0, seed=3)
    s.add_balls(centres[:3] + np.eye(dim)[-1] * 0.02, 0.006, 2500.0)
    sim = gr.Simulation(s, MODEL)
    sim.run(time=0.25)
    e = sim.energy()
    assert e["friction_loss"] > 0 and e["dashpot_loss"] > 0
    assert abs(e["residual_relative"]) < 2e-2
    view = sim.contacts.ball_ball
    body = sim.clumps.body
    assert np.array_equal(view.clump, body[view.pairs])          # the contact view's bodies
    assert np.all((view.clump[:, 0] < 0) | (view.clump[:, 0] != view.clump[:, 1]))
    assert (view.clump >= 0).any() and (view.clump < 0).any()
    walls = sim.contacts.ball_facet
    assert np.array_equal(walls.clump, body[walls.pairs[:, 0]]) and (walls.clump >= 0).any()
    assert np.all(sim.clumps.pos[:, -1] > 0) and np.all(sim.clumps.pos[:, -1] < 0.2)


def test_a_clump_leaves_the_domain_whole(dim):
    s = gr.Scene(dim=dim, gravity=None, domain=((0.0,) * dim, (0.2,) * dim))
    p, r = dumbbell(dim, x=0.1)
    p[:, -1] = 0.1
    s.add_clump(p, r, 2500.0, vel=np.eye(dim)[0] * 3.0)
    s.add_balls([np.full(dim, 0.05)], 0.01, 2500.0)
    sim = gr.Simulation(s, MODEL, on_exit="remove")
    with pytest.warns(UserWarning, match="removed 2 balls"):
        sim.run(time=0.1)
    assert len(sim.clumps) == 0 and len(sim.balls) == 1
    # booked with the velocity of the half step, where exits are found, as for a ball
    assert abs(sim.energy()["residual_relative"]) < 1e-4


def test_add_clumps_places_turned_copies_and_reports_the_tensor():
    template = gr.ClumpTemplate(*L_SHAPE)
    s = gr.Scene(dim=3)
    a = s.add_clumps(template, [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], density=2000.0, seed=7)
    b = gr.Scene(dim=3)
    b.add_clumps(template, [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], density=2000.0, seed=7)
    assert list(a) == [0, 1] and np.array_equal(s.balls.pos, b.balls.pos)   # seeded
    sim = gr.Simulation(s, MODEL)
    I = sim.clumps.inertia
    assert np.allclose(np.linalg.eigvalsh(I[0]), np.linalg.eigvalsh(2000.0 * template.inertia))
    assert not np.allclose(I[0], I[1])                   # two random orientations
    assert np.allclose(sim.clumps.mass, 2000.0 * template.volume)
    assert np.allclose(sim.clumps.pos, [[0, 0, 0], [0.1, 0, 0]], atol=1e-15)
    turned = gr.Scene(dim=3)
    turned.add_clumps(template, [[0.0, 0.0, 0.0]], orientation=np.eye(3), density=2000.0)
    assert np.allclose(turned.balls.pos, L_SHAPE[0] - template.centroid, atol=1e-15)


def test_bad_clump_input_is_refused():
    s = gr.Scene(dim=3)
    template = gr.ClumpTemplate(*L_SHAPE)
    with pytest.raises(InputError, match="density"):
        s.add_clump([[0, 0, 0]], 0.01, density=-1.0)
    with pytest.raises(InputError, match=r"shape \(k, 3\)"):
        s.add_clump([[0, 0]], 0.01, density=1000.0)
    with pytest.raises(InputError, match="orientation"):
        s.add_clumps(template, [[0, 0, 0]], orientation=[1.0, 2.0])
    with pytest.raises(InputError, match="rotations"):
        s.add_clumps(template, [[0, 0, 0]], orientation=2 * np.eye(3))
    with pytest.raises(InputError, match="3D, the scene 2D"):
        gr.Scene(dim=2).add_clumps(template, [[0, 0]])
    s.add_clump([[0, 0, 0]], 0.01, density=1000.0)
    with pytest.raises(InputError, match="deactivation"):
        gr.Simulation(s, MODEL, deactivation=True)


def test_the_liggghts_export_refuses_clumps(tmp_path):
    from granular.tools.liggghts import write_deck
    s = gr.Scene(dim=3)
    s.add_clump([[0, 0, 0], [0.01, 0, 0]], 0.008, density=1000.0)
    with pytest.raises(InputError, match="multi-sphere"):
        write_deck(s, MODEL, tmp_path, steps=10)


# ----------------------------------------------------------------------- the reference
sys.path.insert(0, str(pathlib.Path(__file__).parent))   # tests/ is not a package
from reference_clumps import ClumpReference  # noqa: E402


def random_clump_scene(dim, seed):
    """Clumps of 1-3 overlapping pebbles and free balls in a box, touching from the
    start, with random velocities and spins."""
    rng = np.random.default_rng(seed)
    s = gr.Scene(dim=dim)
    size = np.array([0.08, 0.05, 0.05])[:dim]
    s.add_wall(gr.walls.box(np.zeros(dim), size))
    sites = [np.array(p) for p in np.ndindex(*([4, 3, 3][:dim]))]
    for k, site in enumerate(sites[:14 if dim == 2 else 20]):
        centre = 0.008 + site * 0.012 + rng.uniform(-0.001, 0.001, dim)
        if k % 3 == 2:
            s.add_balls([centre], rng.uniform(0.005, 0.007), 1600.0,
                        vel=[rng.normal(0, 0.3, dim)],
                        omega=rng.normal(0, 30, 1 if dim == 2 else (1, 3)))
            continue
        k_peb = 1 + k % 3
        offsets = rng.uniform(-0.0025, 0.0025, (k_peb, dim))
        s.add_clump(centre + offsets, rng.uniform(0.0035, 0.0045, k_peb), 1600.0,
                    vel=rng.normal(0, 1.5, dim),
                    omega=rng.normal(0, 30) if dim == 2 else rng.normal(0, 30, 3))
    return s


@pytest.mark.filterwarnings("ignore:Simulation:UserWarning")   # the overlaps of the start
@pytest.mark.parametrize("seed, alpha", [(0, 0.0), (1, 0.3)])
def test_the_engine_moves_clumps_as_the_plain_numpy_reference(dim, seed, alpha):
    scene = random_clump_scene(dim, seed)
    model = gr.LinearModel(emod=1e6, kratio=0.8, fric=0.3, dp_nratio=0.2)
    sim = gr.Simulation(scene, model, local_damping=alpha, max_initial_overlap=1.0)
    ref = ClumpReference.from_scene(scene, model, sim.dt, local_damping=alpha)
    touched = set()
    for step in range(100):
        sim.cycle()
        ref.cycle()
        view = sim.contacts.ball_ball
        touched |= {tuple(p) for p in view.pairs[view.touching]}
        speed = max(np.abs(ref.vel).max(), 1e-3)
        for name, ours, theirs, floor in (
                ("pos", sim.balls.pos, ref.pos, 0.004),
                ("vel", sim.balls.vel, ref.vel, speed),
                ("omega", sim.balls.omega, ref.omega, speed / 0.004),
                ("clump pos", sim.clumps.pos, ref.clump_pos, 0.004),
                ("clump omega", sim.clumps.omega, ref.clump_omega, speed / 0.004)):
            assert np.allclose(ours, theirs, rtol=1e-9, atol=1e-9 * floor), (step, name)
    body = sim.clumps.body
    assert len([p for p in touched if max(body[list(p)]) >= 0]) >= 3   # clumps collided


@pytest.mark.filterwarnings("ignore:Simulation:UserWarning")
def test_clumps_give_the_same_run_on_one_and_two_threads(dim):
    runs = []
    for threads in (1, 2):
        sim = gr.Simulation(random_clump_scene(dim, 0), MODEL, max_initial_overlap=1.0,
                            threads=threads)
        sim.run(steps=300)
        runs.append((sim.balls.pos.copy(), sim.clumps.quat.copy()))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])


# ----------------------------------------------------------------------- grains of shape
def test_the_dumbbell_grain_has_its_aspect_ratio_and_reach(dim):
    from granular.scenes.collapse import grain_template
    for name, aspect in (("clump2", 1.5), ("clump2:2.5", 2.5)):
        t = grain_template(name, dim)
        assert t.aspect_ratio() == pytest.approx(aspect, rel=1e-12)
        assert t.reach == pytest.approx(1.0, rel=1e-12)
    assert grain_template("balls", dim) is None
    for bad in ("clump3", "clump2:0.5", "clump2:x"):
        with pytest.raises(InputError, match="grains"):
            grain_template(bad, dim)


def test_a_column_of_clumps_settles_denser_than_inscribed_and_fills_h(tmp_path,
                                                                     monkeypatch):
    """The clumps, inscribed in a taller ball packing, settle to the porosity of settled
    dumbbells (below the inscribed one) and still fill the column to H."""
    from granular.scenes.collapse import TABLE1, column_porosity, column_scene, pack_column
    monkeypatch.setenv("GRANULAR_CACHE_DIR", str(tmp_path))
    grains, info = column_scene(1, dim=2, scale=3.0, grains="clump2")
    L, H = info["L"], info["H"]
    ball_pos, ball_radius = pack_column(2, L, H, r_min=3.0 * TABLE1["r_min"])
    inscribed = 1.0 - (1.0 - column_porosity(ball_pos, ball_radius, 2, L, H)) * 0.71511
    assert 0.1 < info["porosity"] < inscribed - 0.1
    c = np.array(grains.clumps.centroid)
    assert len(c) == info["particles"] == len(grains.balls) // 2
    assert c[:, -1].max() <= H and c[:, -1].max() > H - 2.0 * ball_radius.max()
    assert c[:, 0].min() > 0 and c[:, 0].max() < L
    again, info_again = column_scene(1, dim=2, scale=3.0, grains="clump2")    # cached
    assert np.array_equal(again.balls.pos, grains.balls.pos)
    assert len(list(tmp_path.rglob("*.npz"))) >= 2


def test_the_cli_refuses_an_unknown_grain_in_one_line(capsys):
    from granular.cli import main
    with pytest.raises(SystemExit) as stop:
        main(["collapse", "--grains", "cubes"])
    assert stop.value.code == 2
    assert "--grains" in capsys.readouterr().err.strip().splitlines()[-1]
