"""Invariants of the contact forces: Newton's third law, the moment balance, the Coulomb
limit per contact, objectivity of the shear spring under rigid rotation, one contact per
wall seam, and results that do not depend on the number of threads.

These read the engine's public contact views (``sim.contacts.ball_ball``,
``sim.contacts.ball_facet``: pairs, force, history...) and check them against geometry
recomputed here from the ball positions.
"""
import inspect
import math
import warnings

import numba
import numpy as np
import pytest

import granular as gr

R = 0.01
RHO = 1600.0
EMOD = 1e6
MU = 0.35
G = 9.81


def as3(v):
    v = np.asarray(v, dtype=float)
    if v.shape[-1] == 3:
        return v
    return np.concatenate([v, np.zeros(v.shape[:-1] + (1,))], axis=-1)


def torque3(sim):
    t = sim.balls.torque_angular
    return np.hstack([np.zeros((t.shape[0], 2)), t]) if sim.dim == 2 else t.copy()


def big_domain(dim, size=1.0):
    return (np.full(dim, -size), np.full(dim, size))


def rotation_matrix(axis, angle):
    """Rodrigues: rotation by ``angle`` about unit ``axis`` (3x3)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def cluster(dim, rng, per_axis, squeeze=0.97, jitter=0.1):
    """Balls on a lattice, squeezed so that neighbours overlap (a few % of R)."""
    g = np.arange(per_axis) * 2 * R * squeeze
    pos = np.stack(np.meshgrid(*[g] * dim, indexing="ij"), -1).reshape(-1, dim)
    pos = pos + rng.uniform(-jitter, jitter, size=pos.shape) * 0.02 * R
    radius = R * rng.uniform(0.99, 1.01, size=pos.shape[0])
    return pos - pos.mean(axis=0), radius


def pair_geometry(sim):
    """Owner, other, unit normal (owner -> other) and overlap of every listed pair."""
    owner, other = sim.contacts.ball_ball.pairs.T
    b = sim.balls
    d = b.pos[other] - b.pos[owner]
    dist = np.linalg.norm(d, axis=1)
    return owner, other, d / dist[:, None], b.radius[owner] + b.radius[other] - dist


def free_cluster_sim(dim, seed=1, model=None, steps=6):
    """A free cluster, barely overlapping and thrown together (inward velocities), spinning:
    its contacts are loaded for about 15 steps, some sticking and some sliding."""
    rng = np.random.default_rng(seed)
    pos, radius = cluster(dim, rng, 5 if dim == 2 else 3, squeeze=0.995)
    n = pos.shape[0]
    vel = -10.0 * pos + rng.normal(0.0, 0.1, size=(n, dim))
    omega = rng.normal(0.0, 30.0, size=n if dim == 2 else (n, 3))
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim, domain=big_domain(dim))
    scene.add_balls(pos, radius, density=RHO, vel=vel, omega=omega)
    if model is None:
        model = gr.LinearModel(emod=EMOD, kratio=1.5, fric=MU, dp_nratio=0.2, dp_sratio=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # "balls start overlapping" is intended
        sim = gr.Simulation(scene, model)
    sim.run(steps=steps)
    return sim


# ----------------------------------------------------------------------------- Newton
@pytest.mark.parametrize("dim", [2, 3])
def test_forces_and_moments_balance(dim):
    """Without gravity or walls, the contact forces sum to zero and so do the moments about
    the origin (torques plus x cross F): Eq. (10) applies +F and -F at one contact point."""
    sim = free_cluster_sim(dim)
    b = sim.balls
    owner, other, normal, delta = pair_geometry(sim)
    assert np.sum(delta > 0) >= (10 if dim == 2 else 12)        # a real cluster
    shear = sim.contacts.ball_ball.history["shear"]
    assert np.any(np.linalg.norm(shear, axis=1) > 0)             # with shear forces
    F = b.force
    scale = np.abs(F).sum()
    assert scale > 0
    np.testing.assert_allclose(F.sum(axis=0), 0.0, atol=1e-12 * scale)
    moment = np.cross(as3(b.pos), as3(F)) + torque3(sim)
    m_scale = np.abs(np.cross(as3(b.pos), as3(F))).sum() + np.abs(torque3(sim)).sum()
    np.testing.assert_allclose(moment.sum(axis=0), 0.0, atol=1e-12 * m_scale)
    # moments come from the pair forces at the contact point: spin torque is non-trivial
    assert np.abs(torque3(sim)).sum() > 1e-6 * m_scale


@pytest.mark.parametrize("dim", [2, 3])
def test_force_on_each_ball_is_the_sum_of_its_pair_forces(dim):
    """The gathered force equals the pair forces summed from the pair list (+F on j, -F on i)."""
    sim = free_cluster_sim(dim, seed=2)
    view = sim.contacts.ball_ball
    owner, other = view.pairs.T
    expected = np.zeros_like(sim.balls.force)
    np.add.at(expected, other, view.force)
    np.add.at(expected, owner, -view.force)
    np.testing.assert_allclose(sim.balls.force, expected, rtol=1e-12,
                               atol=1e-12 * np.abs(expected).max())


# ----------------------------------------------------------------------------- Coulomb
def _coulomb_check(model, normals, delta, force, kn, tol=1e-9):
    """|F_t| <= mu kn delta for every touching contact; returns the ratios |F_t| / (mu F_n)."""
    on = delta > 0
    f = force[on]
    n = normals[on]
    fn = kn[on] * delta[on]
    ft = f - np.sum(f * n, axis=1)[:, None] * n
    ratio = np.linalg.norm(ft, axis=1) / (model.fric * fn)
    assert np.all(ratio <= 1.0 + tol), f"shear above the Coulomb limit: max ratio {ratio.max()}"
    return ratio


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("dp_nratio", [0.0, 0.3])
def test_coulomb_limit_every_ball_contact(dim, dp_nratio):
    """|F_shear| <= mu F_n (F_n the spring part, Eq. (9)) on every ball-ball contact, and
    sliding contacts sit exactly on the limit."""
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU, dp_nratio=dp_nratio)
    sim = free_cluster_sim(dim, seed=3, model=model, steps=1)
    ratios = []
    for _ in range(8):
        sim.run(steps=2)
        owner, other, normal, delta = pair_geometry(sim)
        kn, _ = model.stiffness(sim.balls.radius[owner], sim.balls.radius[other], dim)
        force = sim.contacts.ball_ball.force
        ratios.append(_coulomb_check(model, normal, delta, force, kn))
        if dp_nratio == 0.0:    # without a normal dashpot the normal part is kn delta
            on = delta > 0
            fnorm = np.sum(force[on] * normal[on], axis=1)
            np.testing.assert_allclose(fnorm, kn[on] * delta[on], rtol=1e-9)
    ratios = np.concatenate(ratios)
    assert ratios.size > 100
    assert np.sum(ratios > 1 - 1e-9) > 0, "no contact slid: the test checks nothing"
    assert np.sum(ratios < 0.9) > 0, "no contact stuck: the test checks little"


@pytest.mark.parametrize("dim", [2, 3])
def test_coulomb_limit_wall_contacts(dim):
    """The same limit on ball-wall contacts: balls thrown sideways onto a floor."""
    rng = np.random.default_rng(5)
    n = 12
    pos = np.zeros((n, dim))
    pos[:, 0] = np.arange(n) * 3 * R - 0.15
    if dim == 3:
        pos[:, 1] = rng.uniform(-0.1, 0.1, n)
    pos[:, -1] = R * 1.001
    vel = np.zeros((n, dim))
    vel[:, :-1] = rng.normal(0.0, 0.5, size=(n, dim - 1))
    vel[:, -1] = -0.3
    omega = rng.normal(0.0, 30.0, size=n if dim == 2 else (n, 3))
    scene = gr.Scene(dim=dim, domain=big_domain(dim))
    scene.add_balls(pos, R, density=RHO, vel=vel, omega=omega)
    lo = np.full(dim, -0.3)
    lo[-1] = 0.0
    scene.add_wall(gr.walls.box(lo, np.full(dim, 0.3)))
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU)
    sim = gr.Simulation(scene, model)
    kn_wall = model.normal_stiffness(R, dim=dim)
    ratios = []
    for _ in range(20):
        sim.run(steps=1)
        view = sim.contacts.ball_facet
        on = view.touching
        ball = view.pairs[on, 0]
        # every touching contact is on the floor (z = 0): normal -z, overlap R - z
        np.testing.assert_allclose(view.overlap[on], R - sim.balls.pos[ball, -1], rtol=1e-9)
        np.testing.assert_allclose(view.normal[on, -1], -1.0, rtol=1e-12)
        # the view's force is the force on the wall: the Coulomb check is sign-blind
        ratios.append(_coulomb_check(model, view.normal[on], view.overlap[on],
                                     view.force[on], np.full(on.sum(), kn_wall)))
    ratios = np.concatenate(ratios)
    assert ratios.size >= 5 * n
    assert np.sum(ratios > 1 - 1e-9) > 0, "no wall contact slid"


# ----------------------------------------------------------------------------- rigid rotation
def _rigid_rotation_run(dim, axis, steps=400, total_angle=math.pi / 2):
    """Two touching balls spun as one rigid body about their mid-point.

    Each step the balls are put at their exact rotated positions with velocities chosen so
    that, after the drift, the relative contact velocity is exactly zero (v_j - v_i =
    w x d' with d' the drifted line of centres); both spins equal w. Fixed balls keep these
    velocities through the step. A shear spring force set at the start must then only turn
    with the contact plane: same magnitude, perpendicular to the normal, rotated like the
    pair. Returns the per-step (shear, normal, expected shear direction).
    """
    n0 = np.array([1.0, 0.0, 0.0])
    overlap = 0.02 * R
    d0 = (2 * R - overlap) * n0
    scene = gr.Scene(dim=dim, gravity=(0.0,) * dim, domain=big_domain(dim))
    pos = np.array([-0.5 * d0, 0.5 * d0])[:, :dim]
    scene.add_balls(pos, R, density=RHO, fixed=True)
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # "balls start overlapping" is intended
        sim = gr.Simulation(scene, model)
    dt = sim.dt
    w = np.asarray(axis, dtype=float)
    w = w / np.linalg.norm(w) * total_angle / (steps * dt)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    fn = model.normal_stiffness(R, R, dim=dim) * overlap
    s0 = np.array([0.0, 0.6, 0.0]) if dim == 2 else np.array([0.0, 0.6, 0.8])
    s0 = 0.5 * MU * fn * s0 / np.linalg.norm(s0)                # well inside the limit
    assert len(sim.contacts.ball_ball) == 1
    sim.ball_contacts.set_history("shear", 0, s0[:dim])
    out = []
    for k in range(steps):
        Rk = rotation_matrix(w, np.linalg.norm(w) * k * dt)
        d = Rk @ d0
        d_drift = np.linalg.solve(np.eye(3) - dt * W, d)           # d' = d + (w x d') dt
        v_rel = W @ d_drift
        b = sim.balls
        b.pos[:] = np.array([-0.5 * d, 0.5 * d])[:, :dim]
        b.vel[:] = np.array([-0.5 * v_rel, 0.5 * v_rel])[:, :dim]
        if dim == 2:
            b.omega[:] = w[2]
        else:
            b.omega[:] = w
        sim.run(steps=1)
        view = sim.contacts.ball_ball
        assert len(view) == 1
        normal = as3(b.pos[1] - b.pos[0])
        normal /= np.linalg.norm(normal)
        expected = rotation_matrix(w, np.linalg.norm(w) * (k + 1) * dt) @ s0
        out.append((as3(view.history["shear"][0]).copy(), normal, expected))
    assert sim.rebuilds > 1           # the pair list was rebuilt and the history carried
    return out, np.linalg.norm(s0)


ROTATIONS = [(2, (0.0, 0.0, 1.0)), (3, (0.0, 0.0, 1.0)), (3, (0.0, 1.0, 0.0)),
             (3, (0.0, 0.6, 0.8)), (3, (1.0, 1.0, 1.0))]


@pytest.mark.parametrize("dim,axis", ROTATIONS)
def test_rigid_rotation_keeps_shear_magnitude(dim, axis):
    """Rigid rotation of a touching pair does not load or unload the shear spring."""
    out, s_mag = _rigid_rotation_run(dim, axis)
    for k, (s, normal, _) in enumerate(out):
        assert np.linalg.norm(s) == pytest.approx(s_mag, rel=1e-9), f"step {k}"
        assert abs(np.dot(s, normal)) <= 1e-9 * s_mag, f"step {k}: shear not in contact plane"


@pytest.mark.parametrize("dim,axis", ROTATIONS)
def test_rigid_rotation_turns_shear_with_the_pair(dim, axis):
    """...and the shear force turns with the pair (objectivity). For a spin with a
    component about the contact normal (a twist) the stored force must turn about the
    normal too (PFC's second rotation by the mean spin about n), not stay fixed in space."""
    out, s_mag = _rigid_rotation_run(dim, axis)
    angles = [math.acos(np.clip(np.dot(s, e) / (np.linalg.norm(s) * np.linalg.norm(e)), -1, 1))
              for s, _, e in out]
    assert max(angles) < 0.02, (f"shear direction drifts {math.degrees(max(angles)):.1f} deg "
                                "from the rigidly rotated one")


# ----------------------------------------------------------------------------- wall seams
def floor_wall(dim, kind, h=0.2):
    if dim == 2:
        if kind == "seam":
            return gr.Wall([[[-h, 0.0], [0.0, 0.0]], [[0.0, 0.0], [h, 0.0]]], name="floor")
        raise ValueError(kind)
    corners = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]], dtype=float)
    if kind == "seam":      # two triangles sharing the diagonal through the origin
        a, b, c, d = corners
        return gr.Wall([[a, b, c], [a, c, d]], name="floor")
    if kind == "fan":       # four triangles sharing the vertex at the origin
        o = np.zeros(3)
        return gr.Wall([[corners[k], corners[(k + 1) % 4], o] for k in range(4)], name="floor")
    raise ValueError(kind)


SEAM_CASES = [(2, "seam", (0.0,)), (2, "seam", (0.013,)), (2, "seam", (-0.3,)),
              (3, "seam", (0.0, 0.0)), (3, "seam", (0.01, -0.01)), (3, "seam", (0.05, 0.0)),
              (3, "seam", (0.3, 0.3)), (3, "fan", (0.0, 0.0)), (3, "fan", (0.013, 0.0)),
              (3, "fan", (0.01, 0.01)), (3, "fan", (-0.2, 0.07))]


def _settle_on(dim, walls, x, gravity=None, time=0.04, fric=MU):
    scene = gr.Scene(dim=dim, gravity=gravity, domain=big_domain(dim, 0.5))
    scene.add_balls(np.asarray(x, dtype=float)[None, :], R, density=RHO)
    for w in walls:
        scene.add_wall(w)
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=fric)
    sim = gr.Simulation(scene, model, local_damping=0.7)
    sim.run(time=time)
    return sim, model


@pytest.mark.parametrize("dim,kind,offset", SEAM_CASES)
def test_seam_gives_one_contact(dim, kind, offset):
    """A ball resting exactly over (or just beside) a shared edge or vertex of a flat floor
    gets one active contact, carrying m g, with the overlap m g / kn of one contact."""
    x = np.array(list(np.asarray(offset) * R) + [R])
    sim, model = _settle_on(dim, [floor_wall(dim, kind)], x)
    b = sim.balls
    m = b.mass[0]
    view = sim.contacts.ball_facet
    assert int(np.sum(view.touching)) == 1, \
        f"{int(np.sum(view.touching))} active contacts, expected 1"
    assert len(view) >= 2                             # several facets were candidates
    f = -view.force[view.touching][0]                 # the force on the ball
    assert f[-1] == pytest.approx(m * G, rel=1e-4)
    np.testing.assert_allclose(f[:-1], 0.0, atol=1e-9 * m * G)
    np.testing.assert_allclose(sim.wall_forces()[0], -f, rtol=1e-12)
    overlap = R - b.pos[0, -1]
    assert overlap == pytest.approx(m * G / model.normal_stiffness(R, dim=dim), rel=1e-3)
    np.testing.assert_allclose(b.pos[0, :-1], x[:-1], atol=1e-9)   # no sideways push


@pytest.mark.parametrize("dim", [2, 3])
def test_two_coplanar_walls_give_one_contact(dim):
    """Two separate walls that together form one flat floor: a ball on their common edge
    is one physical contact, not two springs in parallel (double stiffness, half overlap)."""
    h = 0.2
    if dim == 2:
        walls = [gr.Wall([[[-h, 0.0], [0.0, 0.0]]], name="left"),
                 gr.Wall([[[0.0, 0.0], [h, 0.0]]], name="right")]
    else:
        left = [[[-h, -h, 0], [0, -h, 0], [0, h, 0]], [[-h, -h, 0], [0, h, 0], [-h, h, 0]]]
        right = [[[0, -h, 0], [h, -h, 0], [h, h, 0]], [[0, -h, 0], [h, h, 0], [0, h, 0]]]
        walls = [gr.Wall(left, name="left"), gr.Wall(right, name="right")]
    x = np.zeros(dim)
    x[-1] = R
    sim, model = _settle_on(dim, walls, x)
    m = sim.balls.mass[0]
    assert int(np.sum(sim.contacts.ball_facet.touching)) == 1
    assert R - sim.balls.pos[0, -1] == pytest.approx(m * G / model.normal_stiffness(R, dim=dim),
                                                     rel=1e-3)


CORNERS = [(2, 2), (3, 2), (3, 3)]


@pytest.mark.parametrize("dim,walls_touched", CORNERS)
def test_concave_corner_gives_one_contact_per_wall_face(dim, walls_touched):
    """A ball pushed into a concave corner of a box touches floor and side(s): one contact
    each, and together they carry the ball's weight. Frictionless, so that the split of
    the weight between the contacts is determinate (m g / sqrt(k) each)."""
    lo, hi = np.zeros(dim), np.full(dim, 0.2)
    box = gr.walls.box(lo, hi)
    g_dir = np.zeros(dim)
    g_dir[-1] = -1.0
    x = np.full(dim, 0.1)
    x[-1] = R
    for axis in range(walls_touched - 1):       # lean against the side(s) at lo
        g_dir[axis] = -1.0
        x[axis] = R
    g_dir /= np.linalg.norm(g_dir)
    sim, model = _settle_on(dim, [box], x, gravity=tuple(G * g_dir), time=0.05, fric=0.0)
    view = sim.contacts.ball_facet
    active = view.touching
    assert int(active.sum()) == walls_touched
    m = sim.balls.mass[0]
    on_ball = -view.force[active]
    np.testing.assert_allclose(on_ball.sum(axis=0), -m * G * g_dir, atol=1e-4 * m * G)
    normals = view.normal[active]
    # the contacts point at distinct faces (mutually perpendicular normals)
    gram = normals @ normals.T
    np.testing.assert_allclose(gram, np.eye(walls_touched), atol=1e-6)
    kn = model.normal_stiffness(R, dim=dim)
    per_contact = np.linalg.norm(on_ball, axis=1)
    np.testing.assert_allclose(per_contact, m * G * abs(g_dir[-1]), rtol=1e-3)
    np.testing.assert_allclose(view.overlap[active], per_contact / kn, rtol=1e-3)


# ----------------------------------------------------------------------------- threads
def _threaded_run(dim, threads):
    """A small pile run with ``threads`` numba threads (the Simulation's own ``threads=``
    option where it has one, since it picks the count itself otherwise)."""
    numba.set_num_threads(threads)
    kw = {"threads": threads} if "threads" in inspect.signature(gr.Simulation).parameters else {}
    from granular.scenes import lattice_pile
    scene = lattice_pile(dim, 120 if dim == 2 else 100, seed=4)
    rng = np.random.default_rng(0)
    scene.balls.vel[:] = rng.normal(0, 0.2, size=scene.balls.vel.shape)
    model = gr.LinearModel(emod=EMOD, kratio=1.5, fric=MU, dp_nratio=0.1, dp_sratio=0.1)
    sim = gr.Simulation(scene, model, local_damping=0.1, **kw)
    seen = []
    sim.run(steps=400, callback=lambda s: seen.append(numba.get_num_threads()), every=100)
    if kw:
        assert sim.threads == threads
    assert set(seen) <= {threads}
    return sim


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 numba threads")
@pytest.mark.parametrize("dim", [2, 3])
def test_results_independent_of_thread_count(dim):
    before = numba.get_num_threads()
    try:
        one = _threaded_run(dim, 1)
        two = _threaded_run(dim, 2)
    finally:
        numba.set_num_threads(before)
    assert one.rebuilds > 1 and np.any(one.balls.vel != 0)
    for name in ("pos", "vel", "angular", "force", "torque_angular"):
        assert np.array_equal(getattr(one.balls, name), getattr(two.balls, name)), name
    assert np.array_equal(one.contacts.ball_ball.history["shear"],
                          two.contacts.ball_ball.history["shear"])
