"""The compiled engine against ``tests/reference.py``, cycle by cycle.

Random small scenes (seeded): 24-30 balls of spread radii, overlapping each other and
the walls a little from the start, with random velocities and spins (spread over 1.5
decades, so that some contacts stick and others slide), in a box with a baffle. The
engine (``gr.Simulation``) and the plain-NumPy reference start from the same state and
run the same cycles; after every cycle positions, velocities, spins, total forces and
moments must agree to ``RTOL`` (relative), with an absolute floor of ``RTOL`` times a
scale of the scene: R_MIN for positions, the largest speed, the largest spin (at least
speed / R_MIN), the largest force (gravity at least), the largest moment (at least
force x R_MAX).

Only the engine's public state is read: ``sim.balls.pos, .vel, .omega, .force, .torque,
.mass, .inertia``, ``sim.time``, ``sim.dt``, ``sim.local_damping``.

The last two tests are strict expected failures (in 3D, or in both dimensions): they
document where the reference, which states the physics as we believe it should be, and
the engine part ways. When the engine changes there they pass, and strict mode turns
that into a failure: then drop the mark.
"""
import math
import pathlib
import sys
import warnings

import numpy as np
import pytest

import granular as gr

sys.path.insert(0, str(pathlib.Path(__file__).parent))   # tests/ is not a package
from reference import Reference, closest_point_on_facet, to_3d  # noqa: E402

#: Agreement asked of every compared quantity, relative (see the module docstring).
RTOL = 1e-9
#: Cycles run per scene.
STEPS = 50
R_MIN, R_MAX = 0.004, 0.006         # Table 1: R_min 4 mm; a wider spread than its 1.25
RHO = 1600.0                        # Table 1
EMOD = 1e6                          # Table 1

#: The engine turns a stored rolling moment about the contact normal with the contact's
#: mean spin, as it turns the shear force; see test_rolling_moment_is_twisted.
ENGINE_TWISTS_ROLLING = True


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


class Mismatch(AssertionError):
    """The engine and the reference disagree beyond the tolerance."""


# ----------------------------------------------------------------------- scenes
def box_size(dim):
    return np.array([0.08, 0.05]) if dim == 2 else np.array([0.06, 0.03, 0.04])


def baffle_span(dim):
    """The extents of a baffle across the whole box (the axes other than x)."""
    hi = box_size(dim)
    return ((0.0,), (hi[1],)) if dim == 2 else ((0.0, 0.0), (hi[1], hi[2]))


def grow_cluster(dim, rng, n, facets, seeds):
    """Up to ``n`` balls grown from the ``seeds`` (points where a ball of radius R_MAX
    touches walls): each new ball overlaps one placed ball by 0.5-3.5 % of the smaller
    radius and overlaps nothing (balls or facets) by more than 4 % (the engine warns from
    5 %), so every ball has a contact from the first step."""
    hi = box_size(dim)
    radius = rng.uniform(R_MIN, R_MAX, n)
    pos = [np.asarray(p, dtype=float) for p in seeds]
    rad = [R_MAX] * len(seeds)
    tries = 0
    while len(pos) < n and tries < 4000:
        tries += 1
        r = radius[len(pos)]
        k = rng.integers(len(pos))
        u = rng.normal(size=dim)
        u /= np.linalg.norm(u)
        p = pos[k] + (rad[k] + r - rng.uniform(0.005, 0.035) * min(rad[k], r)) * u
        if np.any(p < 0.96 * r) or np.any(p > hi - 0.96 * r):
            continue
        d = np.linalg.norm(np.array(pos) - p, axis=1)
        if np.any(rad + r - d > 0.04 * np.minimum(rad, r)):
            continue
        p3 = to_3d(p, dim)
        if any(np.linalg.norm(closest_point_on_facet(p3, f) - p3) < 0.96 * r
               for f in facets):
            continue
        pos.append(p)
        rad.append(r)
    return np.array(pos), np.array(rad)


def corner_seed(dim, x):
    """Where a ball of radius R_MAX touches the floor and a baffle at ``x`` (x > 0: on
    its left, x < 0: on the right of a baffle at -x), overlapping both by 2 %."""
    p = np.full(dim, 0.5 * box_size(dim)[1])
    p[0] = abs(x) - np.sign(x) * 0.98 * R_MAX
    p[-1] = 0.98 * R_MAX
    return p


def random_scene(dim, seed, n=24, rotation=True, n_fixed=0, moving=False):
    """Balls grown from the floor beside a baffle, in a box; optionally moving walls.

    ``moving``: the baffle is pushed into the balls at constant velocity, and a second
    baffle (a gate) is lifted from mid-run, then removed (``remove_at``).
    """
    rng = np.random.default_rng(seed)
    hi = box_size(dim)
    x_baffle = 0.6 * hi[0]
    box = gr.walls.box(np.zeros(dim), hi)
    x_gate = 0.2 * hi[0]
    facets = [to_3d(f, dim) for f in box.facets]
    facets += [to_3d(f, dim) for f in gr.walls.baffle(x_baffle, *baffle_span(dim)).facets]
    if moving:
        facets += [to_3d(f, dim) for f in gr.walls.baffle(x_gate, *baffle_span(dim)).facets]
    seeds = [corner_seed(dim, x_baffle)] + ([corner_seed(dim, -x_gate)] if moving else [])
    pos, radius = grow_cluster(dim, rng, n, facets, seeds)
    n = len(pos)
    # speeds spread over 1.5 decades, so that some contacts stick and others slide
    pace = 10.0 ** rng.uniform(-1.5, 0.0, n)
    vel = rng.normal(0.0, 0.2, (n, dim)) * pace[:, None]
    omega = rng.normal(0.0, 40.0, (n, 1 if dim == 2 else 3)) * pace[:, None]
    omega = omega[:, 0] if dim == 2 else omega
    fixed = np.zeros(n, dtype=bool)
    fixed[rng.choice(n, n_fixed, replace=False)] = True
    scene = gr.Scene(dim=dim, rotation=rotation,
                     domain=(np.full(dim, -0.05), hi + 0.05))
    scene.add_balls(pos, radius, density=RHO, vel=vel, omega=omega, fixed=fixed)
    scene.add_wall(box)
    return scene, x_baffle, x_gate


def add_baffles(scene, x_baffle, x_gate, dt, moving):
    dim = scene.dim
    if not moving:
        scene.add_wall(gr.walls.baffle(x_baffle, *baffle_span(dim)))
        return
    push = np.zeros(dim)
    push[0] = -0.3
    scene.add_wall(gr.walls.baffle(x_baffle, *baffle_span(dim), velocity=push,
                                   name="pusher"))
    # off-grid times, so that t >= start is not decided by round-off
    scene.add_wall(gr.walls.baffle(x_gate, *baffle_span(dim),
                                   velocity=gr.walls.lift(0.5, dim, start=12.5 * dt),
                                   remove_at=30.5 * dt, name="gate"))


def default_dt(scene, model):
    return 0.5 * gr.critical_timestep(scene.balls, model, scene.dim, has_walls=True,
                                      rotation=scene.rotation)


# ----------------------------------------------------------------------- comparison
def assert_matches(sim, ref, step):
    """Engine state == reference state to RTOL, with floors tied to the scene's scales."""
    b = sim.balls
    if not math.isclose(sim.time, ref.time, rel_tol=1e-12):
        raise Mismatch(f"step {step}: time {sim.time} != {ref.time}")
    v_scale = float(np.max(np.abs(ref.vel)))
    f_scale = float(np.max(np.abs(ref.total_force)))   # never 0: gravity
    quantities = (("pos", b.pos, ref.pos, R_MIN),
                  ("vel", b.vel, ref.vel, v_scale),
                  ("omega", b.omega, ref.omega,
                   max(float(np.max(np.abs(ref.omega))), v_scale / R_MIN)),
                  ("force", b.force, ref.total_force, f_scale),
                  ("torque", b.torque, ref.torque,
                   max(float(np.max(np.abs(ref.torque))), f_scale * R_MAX)))
    for name, got, want, scale in quantities:
        got = np.asarray(got)
        err = np.abs(got - want)
        bound = RTOL * (np.abs(want) + scale)
        if np.any(err > bound):
            k = np.unravel_index(np.argmax(err / np.maximum(bound, 1e-300)), err.shape)
            raise Mismatch(f"step {step}: {name}[{k}] engine {got[k]!r} != reference "
                           f"{want[k]!r} (|diff| {err[k]:.3g}, allowed {bound[k]:.3g})")


def run_both(scene, model, dt, steps=STEPS, local_damping=0.0,
             twist_rolling=ENGINE_TWISTS_ROLLING, each=None):
    """Run engine and reference side by side, comparing after every cycle."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # initial overlaps are intended
        sim = gr.Simulation(scene, model, dt=dt, local_damping=local_damping)
    ref = Reference.from_scene(scene, model, sim.dt, sim.local_damping,
                               twist_rolling=twist_rolling)
    np.testing.assert_allclose(sim.balls.mass, ref.mass, rtol=1e-14)      # Eq. (14)
    np.testing.assert_allclose(sim.balls.inertia, ref.inertia, rtol=1e-14)
    assert ref.counts["ball-ball"] > 0 and ref.counts["ball-wall"] > 0, \
        "the scene must start with ball-ball and ball-wall contacts"
    assert_matches(sim, ref, 0)
    for step in range(1, steps + 1):
        sim.run(steps=1)
        ref.cycle()
        assert_matches(sim, ref, step)
        if each is not None:
            each(sim, ref, step)
    # the scene really moved, and kept touching
    assert np.max(np.abs(sim.balls.pos - scene.balls.pos)) > 1e-2 * R_MIN
    return sim, ref


def linear(**kw):
    return gr.LinearModel(emod=EMOD, **kw)


# ----------------------------------------------------------------------- the tests
def test_frictionless_without_rotation(dim):
    """Normal springs and dashpots only (Eq. (1)–Eq. (5)); spins are never read or changed."""
    scene, xb, xg = random_scene(dim, seed=10 + dim, rotation=False)
    model = linear(kratio=1.0, fric=0.0, dp_nratio=0.2)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    sim, ref = run_both(scene, model, dt)
    assert np.all(sim.balls.torque == 0.0) and np.all(sim.balls.omega == scene.balls.omega)


def test_friction_and_rotation(dim):
    """The shear spring and its Coulomb limit (Eq. (6)–Eq. (9)), moments (Eq. (10))."""
    scene, xb, xg = random_scene(dim, seed=20 + dim)
    model = linear(kratio=1.5, fric=0.35)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    _, ref = run_both(scene, model, dt)
    assert ref.counts["sliding"] > 0 and ref.counts["sticking"] > 0


@pytest.mark.parametrize("dp_mode", [0, 1, 2, 3])
def test_rolling_resistance_and_dashpots(dim, dp_mode):
    """Rolling resistance (rrlinear) and both dashpots in each of PFC's dashpot modes."""
    scene, xb, xg = random_scene(dim, seed=30 + 4 * dim + dp_mode)
    model = linear(kratio=1.2, fric=0.35, dp_nratio=0.4, dp_sratio=0.3, dp_mode=dp_mode,
                   rr_fric=0.3)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    _, ref = run_both(scene, model, dt)
    assert ref.counts["sliding"] > 0 and ref.counts["sticking"] > 0
    assert ref.counts["rolling limit"] > 0
    if dp_mode in (1, 3):
        assert ref.counts["no-tension"] > 0
    if dp_mode in (2, 3):
        assert ref.counts["shear dashpot off"] > 0


def test_direct_stiffnesses(dim):
    """kn and ks given directly instead of the deformability rule."""
    scene, xb, xg = random_scene(dim, seed=40 + dim)
    kn = 1e6 if dim == 2 else 1e4
    model = gr.LinearModel(kn=kn, ks=0.4 * kn, fric=0.3, dp_nratio=0.1, rr_fric=0.2)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    run_both(scene, model, dt)


def test_local_damping_and_fixed_balls(dim):
    """PFC's local damping on forces and moments; fixed balls keep velocity and spin."""
    scene, xb, xg = random_scene(dim, seed=50 + dim, n_fixed=2)
    model = linear(kratio=1.0, fric=0.3, dp_nratio=0.1)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    fixed = scene.balls.fixed
    touched = []

    def held(sim, ref, step):
        np.testing.assert_array_equal(sim.balls.vel[fixed], scene.balls.vel[fixed])
        np.testing.assert_array_equal(sim.balls.omega[fixed], scene.balls.omega[fixed])
        contact = sim.balls.force[fixed] - sim.balls.mass[fixed, None] * scene.gravity
        touched.append(np.any(contact != 0.0))

    run_both(scene, model, dt, local_damping=0.3, each=held)
    assert all(touched[:5])                                  # pushed, and still held


def test_moving_lifted_and_removed_walls(dim):
    """A baffle pushed into the balls, a gate lifted from mid-run and then removed."""
    scene, xb, xg = random_scene(dim, seed=60 + dim, n=30, moving=True)
    model = linear(kratio=1.0, fric=0.35, dp_nratio=0.2, dp_sratio=0.1, rr_fric=0.2)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=True)
    touched = dict(pusher=False, gate=False)

    def walls_touched(sim, ref, step):
        for key in ref.wall_shear:
            name = scene.walls[key[1]].name
            if name == "pusher" or (name == "gate" and step > 12.5):   # while moving
                touched[name] = True

    _, ref = run_both(scene, model, dt, each=walls_touched)
    assert touched["pusher"] and touched["gate"]
    assert not ref.walls[2]["on"]                        # the gate was removed


def seam_scene(dim, seed):
    """Balls carried across the seams of a floor made of several facets: collinear
    segments (2D), the diagonals of two-triangle squares and the line where two squares
    meet (3D).

    The crossing balls are fixed (held velocity and spin), pressed 2 % into the floor and
    almost rolling: their contacts stick, so the shear force they carry across a seam is
    far from the Coulomb limit and would show if it were lost (a sliding contact would
    rebuild the same force at once). In 3D they also spin about the vertical, which
    twists the shear force. One free ball touches the first, for a ball-ball contact.
    """
    rng = np.random.default_rng(seed)
    if dim == 2:
        xs = [-0.06, -0.02, 0.0, 0.02, 0.06]
        floor = [[[a, 0.0], [b, 0.0]] for a, b in zip(xs[:-1], xs[1:])]
        crossings = [(np.array([x, 0.0]), np.array([1.0, 0.0])) for x in xs[1:-1]]
    else:
        floor = []
        for x0 in (-0.06, 0.0):                 # two squares side by side, 4 triangles
            a = np.array([x0, -0.06, 0.0])
            u, v = np.array([0.06, 0.0, 0.0]), np.array([0.0, 0.12, 0.0])
            floor += [[a, a + u, a + u + v], [a, a + u + v, a + v]]
        across = np.array([2.0, -1.0, 0.0]) / math.sqrt(5.0)   # normal to the diagonals
        crossings = [(np.array([-0.03, 0.0, 0.0]), across),
                     (np.array([0.0, -0.03, 0.0]), np.array([1.0, 0.0, 0.0])),
                     (np.array([0.03, 0.0, 0.0]), across)]
    n = len(crossings)
    radius = rng.uniform(R_MIN, R_MAX, n + 1)
    pos, vel, omega = [], [], []
    for (point, direction), r in zip(crossings, radius):
        side = rng.choice([-1.0, 1.0])           # approach the seam from either side
        p = point - side * rng.uniform(0.5e-4, 3e-4) * direction
        delta = 0.02 * r
        p[-1] = r - delta
        v = side * rng.uniform(0.25, 0.4) * direction
        slip = rng.normal(0.0, 0.005, dim) * (np.arange(dim) < dim - 1)
        arm = r - 0.5 * delta
        # contact point velocity v + w x (-arm e_up) = slip: almost rolling
        if dim == 2:
            w = (slip[0] - v[0]) / arm
        else:
            w = np.array([-(v[1] - slip[1]) / arm, (v[0] - slip[0]) / arm,
                          rng.normal(0.0, 100.0)])
        pos.append(p)
        vel.append(v)
        omega.append(w)
    lateral = np.array([-1.0, 0.0]) if dim == 2 else np.array([0.0, 1.0, 0.0])
    p = pos[0] + (radius[0] + radius[-1]) * 0.99 * lateral
    p[-1] = radius[-1] * 0.99
    pos.append(p)
    vel.append(rng.normal(0.0, 0.2, dim) * (np.arange(dim) < dim - 1))
    omega.append(rng.normal(0.0, 60.0, None if dim == 2 else 3))
    scene = gr.Scene(dim=dim, domain=(np.full(dim, -0.1), np.full(dim, 0.1)))
    scene.add_balls(np.array(pos), radius, density=RHO, vel=np.array(vel),
                    omega=np.array(omega), fixed=np.arange(n + 1) < n)
    scene.add_wall(gr.Wall(floor, name="floor"))
    return scene


def test_contacts_cross_floor_seams(dim):
    """One contact per ball however the floor is meshed, its shear force and rolling
    moment carried across every seam the contact crosses."""
    scene = seam_scene(dim, seed=70 + dim)
    model = linear(kratio=1.0, fric=0.4, dp_nratio=0.1, rr_fric=0.3)
    dt = default_dt(scene, model)
    _, ref = run_both(scene, model, dt, steps=60)
    crossing = int(np.sum(scene.balls.fixed))
    assert ref.counts["seam"] > 0 and ref.counts["seam hand-over"] >= crossing


# ----------------------------------------------------------------------- where they part
@pytest.mark.parametrize("dim", [2, 3])
def test_rolling_moment_is_twisted(dim):
    """The stored rolling moment turns about the contact normal with the contact's mean
    spin about it, like the shear force: two balls spinning rigidly about their line of
    centres must carry their bending moment along (frame indifference). In 2D every spin
    is normal to every contact normal: there is nothing to twist."""
    scene, xb, xg = random_scene(dim, seed=30 + 4 * dim)
    model = linear(kratio=1.2, fric=0.35, dp_nratio=0.4, dp_sratio=0.3, rr_fric=0.3)
    dt = default_dt(scene, model)
    add_baffles(scene, xb, xg, dt, moving=False)
    run_both(scene, model, dt, twist_rolling=True)


def leave_floor_onto_ramp(dim):
    """A ball that lifts off a floor and, in the very step its floor contact ends,
    touches a 45-degree ramp (another wall). Returns scene, model, dt and that step.

    The ball is fixed (held velocity and spin), so its path is known in advance. It slides
    on the floor (friction stores a shear force) and spins so that its slip on the ramp
    points elsewhere than the floor's shear force turned into the ramp's plane: about the
    vertical in 3D (the ramp contact slips sideways, the floor contact does not); in 2D
    fast enough that its slips on the floor and on the ramp have opposite senses.
    """
    r = R_MAX
    size = 0.2
    hi = np.full(dim, size)
    v = np.zeros(dim)
    v[0], v[-1] = -0.6, 0.15
    z0 = 0.98 * r
    omega = 0.565 / r if dim == 2 else np.array([0.0, 0.0, 90.0])

    def scene_at(ramp):
        scene = gr.Scene(dim=dim, domain=(np.full(dim, -0.1), hi + 0.1))
        p = np.full(dim, 0.5 * size)
        p[0], p[-1] = 0.15, z0
        scene.add_balls([p], r, density=RHO, vel=[v], omega=[omega], fixed=True)
        scene.add_wall(gr.walls.box(np.zeros(dim), hi, name="box"))
        if ramp is not None:          # the plane x + z = ramp, facing the ball
            if dim == 2:
                facets = [[[ramp + 0.01, -0.01], [ramp - 0.05, 0.05]]]
            else:
                a = np.array([ramp + 0.01, 0.0, -0.01])
                b = np.array([ramp - 0.05, 0.0, 0.05])
                w = np.array([0.0, size, 0.0])
                facets = [[a, b, b + w], [a, b + w, a + w]]
            scene.add_wall(gr.Wall(facets, name="ramp"))
        return scene

    model = linear(fric=0.5)
    dt = default_dt(scene_at(None), model)
    lift_off = math.ceil((r - z0) / (v[-1] * dt))     # first step with z >= r
    # x + z of the centre at step k; its distance to the plane x + z = c is
    # (x + z - c) / sqrt 2: just below r at lift-off, just above r the step before
    g = [0.15 + z0 + (v[0] + v[-1]) * k * dt for k in (lift_off - 1, lift_off)]
    c = 0.5 * (g[0] + g[1]) - r * math.sqrt(2.0)
    return scene_at(c), model, dt, lift_off


def test_wall_history_is_not_handed_to_another_wall(dim):
    """A wall contact's shear force belongs to that contact: when a ball leaves one wall
    and touches another in the same step, the new contact starts with no shear force.

    (Until 2026-12-15 the engine gave a new wall contact the history of any contact of
    the ball that ended in that step, on any wall or face; this test caught it.)
    """
    scene, model, dt, lift_off = leave_floor_onto_ramp(dim)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = gr.Simulation(scene, model, dt=dt)
    ref = Reference.from_scene(scene, model, sim.dt)
    walls_of = []
    for step in range(1, lift_off + 3):
        sim.run(steps=1)
        ref.cycle()
        walls_of.append({scene.walls[key[1]].name for key in ref.wall_shear})
        try:
            assert_matches(sim, ref, step)
        except Mismatch:
            # only where the floor lets go as the ramp takes over could they part
            assert step == lift_off and walls_of[-2:] == [{"box"}, {"ramp"}]
            raise
    assert walls_of[lift_off - 2:lift_off] == [{"box"}, {"ramp"}]
