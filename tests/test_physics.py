"""Physics tests: the engine against hand-computed values of the source study's §I
(Eq. (1)–Eq. (14)) and against closed-form solutions of small scenes.

Every expected value here is computed in the test from the paper's equations and the
documented conventions (deformability rule, unit-thickness discs, I = beta m R^2), never
read back from the engine. Every test runs in 2D (discs) and 3D (spheres).

Conventions used by the hand computations:

* mass m = rho pi R^2 (2D, unit thickness) or rho 4/3 pi R^3 (3D); I = beta m R^2 with
  beta = 1/2 (disc) or 2/5 (sphere), Eq. (14).
* kn = A E / L with A = 2 rbar (2D) or pi rbar^2 (3D); ball-ball rbar = min(R1, R2),
  L = R1 + R2; ball-facet rbar = R, L = R. ks = kn / kratio.
* dashpot c = 2 zeta sqrt(m_eff k); undamped contact duration pi sqrt(m_eff / kn);
  restitution exp(-zeta pi / sqrt(1 - zeta^2)).
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import granular as gr

EMOD = 1e6        # [Pa], Table 1
RHO = 1600.0      # [kg/m^3], Table 1
R = 0.01          # [m]
MU = 0.35         # Table 1
G = 9.81          # [m/s^2]


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


# ---------------------------------------------------------------------- hand formulas
def beta_of(dim):
    """Inertia factor of Eq. (14): I = beta m R^2."""
    return 0.5 if dim == 2 else 0.4


def mass_of(radius, rho, dim):
    return rho * math.pi * radius**2 if dim == 2 else rho * 4.0 / 3.0 * math.pi * radius**3


def area_of(r_bar, dim):
    return 2.0 * r_bar if dim == 2 else math.pi * r_bar**2


def kn_pair(r1, r2, dim, emod=EMOD):
    """Deformability rule, ball-ball: A(min R) E / (R1 + R2)."""
    return area_of(min(r1, r2), dim) * emod / (r1 + r2)


def kn_facet(r, dim, emod=EMOD):
    """Deformability rule, ball-facet: A(R) E / R."""
    return area_of(r, dim) * emod / r


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def as3(v):
    """A dim-vector as a 3-vector (z = 0 in 2D)."""
    v = np.asarray(v, dtype=float)
    return v if v.shape[-1] == 3 else np.concatenate([v, np.zeros(v.shape[:-1] + (1,))], axis=-1)


def spin3(w, dim):
    """An angular velocity / moment as a 3-vector: (0, 0, w) in 2D."""
    return np.array([0.0, 0.0, float(w)]) if dim == 2 else np.asarray(w, dtype=float)


def line_of_centres(dim):
    """A contact normal that is not along an axis."""
    return unit([0.6, 0.8]) if dim == 2 else unit([2.0, -1.0, 2.0])


def tangent_of(n, dim):
    """A unit tangent: the paper's t = (-n2, n1) in 2D, n x z normalised in 3D."""
    if dim == 2:
        return np.array([-n[1], n[0]])
    return unit(np.cross(n, [0.0, 0.0, 1.0]))


def no_gravity(dim):
    return (0.0,) * dim


def big_domain(dim, size=1.0):
    return (np.full(dim, -size), np.full(dim, size))


def pair_sim(dim, r1, r2, overlap, vel=None, omega=None, model=None, dt=None,
             density=RHO, origin=0.1):
    """Two balls along ``line_of_centres``: ball 1 at ball 0 + (R1 + R2 - overlap) n."""
    n = line_of_centres(dim)
    x0 = np.full(dim, origin)
    x1 = x0 + (r1 + r2 - overlap) * n
    scene = gr.Scene(dim=dim, gravity=no_gravity(dim), domain=big_domain(dim))
    scene.add_balls(np.array([x0, x1]), radius=np.array([r1, r2]),
                    density=np.broadcast_to(np.asarray(density, dtype=float), (2,)).copy(),
                    vel=vel, omega=omega)
    if model is None:
        model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU)
    return gr.Simulation(scene, model, dt=dt), n


def contact_geometry(pos0, pos1, r0, r1):
    """Eq. (1)–Eq. (3): distance, overlap, normal from ball 0 to 1, contact point."""
    d = pos1 - pos0
    dist = np.linalg.norm(d)                       # Eq. (1)
    delta = r0 + r1 - dist                         # Eq. (2)
    n = d / dist
    x_c = pos0 + (r0 - 0.5 * delta) * n            # Eq. (3)
    return dist, delta, n, x_c


# ---------------------------------------------------------------------- Eq. (1)–Eq. (5), (10)
def test_deformability_rule(dim):
    """model.normal_stiffness / shear_stiffness follow kn = A E / L, ks = kn / kratio."""
    model = gr.LinearModel(emod=EMOD, kratio=2.5, fric=MU)
    for r1, r2 in ((0.01, 0.01), (0.01, 0.004), (0.003, 0.008)):
        kn = kn_pair(r1, r2, dim)
        assert model.normal_stiffness(r1, r2, dim=dim) == pytest.approx(kn, rel=1e-12)
        assert model.shear_stiffness(r1, r2, dim=dim) == pytest.approx(kn / 2.5, rel=1e-12)
    kn = kn_facet(0.007, dim)
    assert model.normal_stiffness(0.007, dim=dim) == pytest.approx(kn, rel=1e-12)
    assert model.shear_stiffness(0.007, dim=dim) == pytest.approx(kn / 2.5, rel=1e-12)


@pytest.mark.parametrize("r1,r2", [(0.01, 0.01), (0.01, 0.006), (0.005, 0.009)])
def test_normal_force_at_construction(dim, r1, r2):
    """Eq. (1)–Eq. (5), (10): two overlapping balls at rest; the forces the Simulation holds
    after construction (the forces of t = 0, used by the first half kick) are
    +-kn delta n along the line of centres."""
    delta = 2e-5
    sim, n = pair_sim(dim, r1, r2, delta)
    f_expected = kn_pair(r1, r2, dim) * delta * n       # Eq. (5), on ball 1 (pushed along +n)
    np.testing.assert_allclose(sim.balls.force[1], f_expected, rtol=1e-9, atol=0)
    np.testing.assert_allclose(sim.balls.force[0], -f_expected, rtol=1e-9, atol=0)


@pytest.mark.parametrize("r1,r2", [(0.01, 0.01), (0.01, 0.006), (0.005, 0.009)])
def test_normal_force_after_one_step(dim, r1, r2):
    """Eq. (1)–Eq. (5), (10) at the positions reached after one cycle: F = kn delta n on the
    ball the normal points to, minus that on the other (Newton 3), no tangential part."""
    sim, _ = pair_sim(dim, r1, r2, 2e-5)
    sim.run(steps=1)
    p = sim.balls.pos
    _, delta, n, _ = contact_geometry(p[0], p[1], r1, r2)
    assert delta > 0
    f_expected = kn_pair(r1, r2, dim) * delta * n
    np.testing.assert_allclose(sim.balls.force[1], f_expected, rtol=1e-9, atol=0)
    np.testing.assert_allclose(sim.balls.force[0], -f_expected, rtol=1e-9, atol=0)


@pytest.mark.filterwarnings("ignore:Simulation. .* start overlapping")
@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(r1=st.floats(0.002, 0.02), r2=st.floats(0.002, 0.02),
       fraction=st.floats(1e-6, 0.2),
       direction=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
           lambda v: np.linalg.norm(v[:2]) > 0.1))
def test_normal_force_any_geometry(dim, r1, r2, fraction, direction):
    """Eq. (1)–Eq. (5), (10) for random radii, overlaps and lines of centres."""
    n = unit(direction[:dim])
    delta = fraction * min(r1, r2)
    x0 = np.full(dim, 0.05)
    scene = gr.Scene(dim=dim, gravity=no_gravity(dim), domain=big_domain(dim))
    scene.add_balls(np.array([x0, x0 + (r1 + r2 - delta) * n]), radius=np.array([r1, r2]),
                    density=RHO)
    sim = gr.Simulation(scene, gr.LinearModel(emod=EMOD, fric=MU))
    _, delta, n, _ = contact_geometry(*sim.balls.pos, r1, r2)
    f_expected = kn_pair(r1, r2, dim) * delta * n
    np.testing.assert_allclose(sim.balls.force[1], f_expected, rtol=1e-6, atol=0)
    np.testing.assert_allclose(sim.balls.force[0], -f_expected, rtol=1e-6, atol=0)


# ---------------------------------------------------------------------- Eq. (6)–Eq. (9)
# Ball 0 is the paper's body phi1, ball 1 is phi2 (the normal points from phi1 to phi2).
R_A, R_B = 0.01, 0.007          # unequal, so that the two arms of Eq. (6) differ
OVERLAP = 1e-5
DT_SHEAR = 2e-5


def spins(dim):
    """Spins whose surface speeds (~2e-3 m/s) dominate the slow tangential velocity, so a
    wrong arm (R instead of R - delta/2) or sign in Eq. (6) shows beyond 1e-5."""
    if dim == 2:
        return np.array([0.2, -0.3])
    return np.array([[0.1, -0.2, 0.15], [-0.25, 0.1, 0.2]])


def shear_pair(dim, speed, steps=1):
    """A touching pair whose contact point slides at ``speed`` along the tangent."""
    n = line_of_centres(dim)
    t = tangent_of(n, dim)
    vel = np.array([-0.5 * speed * t, 0.5 * speed * t])
    omega = spins(dim) if speed < 0.1 else None
    sim, _ = pair_sim(dim, R_A, R_B, OVERLAP, vel=vel, omega=omega, dt=DT_SHEAR)
    v0, w0 = sim.balls.vel.copy(), np.array(sim.balls.omega).copy()
    sim.run(steps=steps)
    return sim, v0, w0


def contact_slip_velocity(pos, v, w, dim):
    """Tangential velocity of ball 1's contact point relative to ball 0's (rigid bodies),
    in the contact plane of the current positions (Eq. (1)–Eq. (3), 6)."""
    _, delta, n, x_c = contact_geometry(pos[0], pos[1], R_A, R_B)
    v_c = [as3(v[k]) + np.cross(spin3(w[k], dim), as3(x_c - pos[k])) for k in (0, 1)]
    v_rel = v_c[1] - v_c[0]
    n3 = as3(n)
    return (v_rel - np.dot(v_rel, n3) * n3)[:dim], n, delta, x_c


def test_shear_force_increment(dim):
    """Eq. (6)–Eq. (8): after one step from zero shear, F_s = -ks V_s dt, opposing the slip."""
    sim, v0, w0 = shear_pair(dim, speed=1e-3)
    v_t, n, _, _ = contact_slip_velocity(sim.balls.pos, v0, w0, dim)
    ks = kn_pair(R_A, R_B, dim)                     # kratio = 1
    f = sim.balls.force[1]                          # no gravity: the contact force on phi2
    f_s = f - np.dot(f, n) * n
    expected = -ks * v_t * sim.dt                   # Eq. (7)–Eq. (8)
    assert np.linalg.norm(expected) < 0.1 * MU * np.dot(f, n)    # well below the limit
    np.testing.assert_allclose(f_s, expected, rtol=0, atol=1e-5 * np.linalg.norm(expected))
    cos = np.dot(f_s, v_t) / (np.linalg.norm(f_s) * np.linalg.norm(v_t))
    assert cos < -1.0 + 1e-9                        # opposes the relative motion
    np.testing.assert_allclose(sim.balls.force[0], -f, rtol=1e-12, atol=0)   # Eq. (10)


def test_shear_scalar_matches_paper_2d():
    """2D, Eq. (6)–Eq. (10) literally: t = (-n2, n1), V_s = (v2 - v1).t - w2 |xC - x2|
    - w1 |xC - x1|, F_s = -ks V_s dt and F = F_n n + F_s t on phi2."""
    dim = 2
    sim, v0, w0 = shear_pair(dim, speed=1e-3)
    p = sim.balls.pos
    _, delta, n, x_c = contact_geometry(p[0], p[1], R_A, R_B)
    t = np.array([-n[1], n[0]])
    v_s = (np.dot(v0[1] - v0[0], t) - w0[1] * np.linalg.norm(x_c - p[1])
           - w0[0] * np.linalg.norm(x_c - p[0]))                         # Eq. (6)
    ks = kn_pair(R_A, R_B, dim)
    f_s = -ks * v_s * sim.dt                                             # Eq. (7)–Eq. (9)
    f_n = kn_pair(R_A, R_B, dim) * delta                                 # Eq. (5)
    f = sim.balls.force[1]
    assert np.dot(f, t) == pytest.approx(f_s, rel=1e-5)
    assert np.dot(f, n) == pytest.approx(f_n, rel=1e-9)
    np.testing.assert_allclose(f, f_n * n + f_s * t, rtol=0, atol=1e-5 * abs(f_s))  # Eq. (10)


def test_shear_force_saturates_at_coulomb_limit(dim):
    """Eq. (9): a fast slip caps the shear force at mu F_n, directed against the slip, and
    it stays capped while the pair keeps sliding."""
    for steps in (1, 5):
        sim, v0, w0 = shear_pair(dim, speed=0.5, steps=steps)
        p = sim.balls.pos
        _, delta, n, _ = contact_geometry(p[0], p[1], R_A, R_B)
        f = sim.balls.force[1]
        f_n = np.dot(f, n)
        assert f_n == pytest.approx(kn_pair(R_A, R_B, dim) * delta, rel=1e-9)
        f_s = f - f_n * n
        trial = kn_pair(R_A, R_B, dim) * 0.5 * sim.dt
        assert trial > 2.0 * MU * f_n                                    # would exceed the cap
        assert np.linalg.norm(f_s) == pytest.approx(MU * f_n, rel=1e-9)
        v_t, _, _, _ = contact_slip_velocity(p, sim.balls.vel, sim.balls.omega, dim)
        cos = np.dot(f_s, v_t) / (np.linalg.norm(f_s) * np.linalg.norm(v_t))
        assert cos < -1.0 + 1e-6


# ---------------------------------------------------------------------- Eq. (10), moments
@pytest.mark.parametrize("speed", [1e-3, 0.5], ids=["sticking", "sliding"])
def test_contact_moments(dim, speed):
    """Eq. (10): each ball's moment is (x_C - x_ball) x F_ball with x_C from Eq. (3);
    in 2D M3 = r1 F2 - r2 F1."""
    sim, _, _ = shear_pair(dim, speed=speed)
    p = sim.balls.pos
    _, _, _, x_c = contact_geometry(p[0], p[1], R_A, R_B)
    for k in (0, 1):
        r = x_c - p[k]
        f = sim.balls.force[k]
        if dim == 2:
            expected = r[0] * f[1] - r[1] * f[0]
            scale = np.linalg.norm(r) * np.linalg.norm(f)
        else:
            expected = np.cross(r, f)
            scale = np.linalg.norm(expected)
        assert np.linalg.norm(expected) > 1e-6 * np.linalg.norm(r) * np.linalg.norm(f)
        np.testing.assert_allclose(sim.balls.torque[k], expected, rtol=0, atol=1e-9 * scale)


# ---------------------------------------------------------------------- collisions
def head_on(dim, r1, r2, rho1, rho2, v_rel, model, dt_per_tc, facet=False):
    """Run a head-on impact (ball-ball, or ball-facet when ``facet``) with no gravity.

    Returns (touch time, separation time, approach speed, separation speed, KE before,
    KE after, m_eff, kn). Crossing times interpolate the gap linearly inside the step
    that straddles it: balls drift in straight lines within a step, so this is exact for
    the computed trajectory.
    """
    n = line_of_centres(dim)
    m1 = mass_of(r1, rho1, dim)
    scene = gr.Scene(dim=dim, gravity=no_gravity(dim), domain=big_domain(dim))
    if facet:
        kn = kn_facet(r1, dim)
        m_eff = m1
        # a floor facet through the origin, normal n; the ball approaches along -n
        if dim == 2:
            t = tangent_of(n, dim)
            facets = [[-0.3 * t, 0.3 * t]]
        else:
            t = tangent_of(n, dim)
            b = np.cross(n, t)
            facets = [[-0.3 * t - 0.3 * b, 0.3 * t - 0.3 * b, 0.3 * b]]
        scene.add_wall(gr.Wall(facets, name="floor"))
    else:
        m2 = mass_of(r2, rho2, dim)
        kn = kn_pair(r1, r2, dim)
        m_eff = m1 * m2 / (m1 + m2)
    t_c = math.pi * math.sqrt(m_eff / kn)
    dt = t_c / dt_per_tc
    gap0 = 3.5 * v_rel * dt
    if facet:
        scene.add_balls((r1 + gap0) * n[None, :], radius=r1, density=rho1,
                        vel=(-v_rel * n)[None, :])
    else:
        # zero total momentum: ball 0 moves along +n, ball 1 along -n
        x0 = np.zeros(dim)
        x1 = x0 + (r1 + r2 + gap0) * n
        u0 = v_rel * m2 / (m1 + m2)
        u1 = v_rel * m1 / (m1 + m2)
        scene.add_balls(np.array([x0, x1]), radius=np.array([r1, r2]),
                        density=np.array([rho1, rho2]), vel=np.array([u0 * n, -u1 * n]))
    sim = gr.Simulation(scene, model, dt=dt)
    ke0 = sim.energy()["kinetic"]

    def gap_and_speed(s):
        if facet:
            x = s.balls.pos[0]
            return np.dot(x, n) - r1, -np.dot(s.balls.vel[0], n)
        d = s.balls.pos[1] - s.balls.pos[0]
        dist = np.linalg.norm(d)
        return dist - r1 - r2, -np.dot(s.balls.vel[1] - s.balls.vel[0], d / dist)

    record = [(sim.time, gap_and_speed(sim)[0])]
    state = {"sep": None}

    def watch(s):
        g, _ = gap_and_speed(s)
        record.append((s.time, g))
        if state["sep"] is None and record[-2][1] < 0.0 <= g:
            state["sep"] = len(record) - 1
        return state["sep"] is not None and len(record) > state["sep"] + 3

    sim.run(steps=int(20 * dt_per_tc), callback=watch)
    assert state["sep"] is not None, "the bodies never separated"
    times, gaps = np.array(record).T
    k_in = int(np.argmax(gaps < 0.0))
    k_out = state["sep"]

    def crossing(k):
        return times[k - 1] + (times[k] - times[k - 1]) * gaps[k - 1] / (gaps[k - 1] - gaps[k])

    _, approach_after = gap_and_speed(sim)
    return dict(t_in=crossing(k_in), t_out=crossing(k_out), v_in=v_rel,
                v_out=-approach_after, ke0=ke0, ke1=sim.energy()["kinetic"],
                m_eff=m_eff, kn=kn, t_c=t_c)


PAIRS = [pytest.param(0.01, 0.01, RHO, RHO, id="equal"),
         pytest.param(0.01, 0.006, RHO, 3000.0, id="unequal")]


@pytest.mark.parametrize("r1,r2,rho1,rho2", PAIRS)
def test_contact_duration_and_elastic_rebound(dim, r1, r2, rho1, rho2):
    """Undamped, frictionless head-on impact at dt = t_c / 50: the contact lasts
    pi sqrt(m_eff / kn) (within 1 %) and returns the kinetic energy (within 1e-4)."""
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=0.0)
    out = head_on(dim, r1, r2, rho1, rho2, 0.2, model, dt_per_tc=50)
    t_c = math.pi * math.sqrt(out["m_eff"] / out["kn"])
    assert gr.contact_duration(model, r1, r2, mass_of(r1, rho1, dim), mass_of(r2, rho2, dim),
                               dim=dim) == pytest.approx(t_c, rel=1e-12)
    assert out["t_out"] - out["t_in"] == pytest.approx(t_c, rel=1e-2)
    assert out["ke1"] == pytest.approx(out["ke0"], rel=1e-4)
    assert out["v_out"] == pytest.approx(out["v_in"], rel=1e-4)


#: Steps per contact for the dashpot tests. The spring-dashpot force jumps to c v at first
#: touch and from -c v to 0 at separation; sampling those jumps on the step grid costs an
#: impulse error of order c v dt, i.e. a restitution error of order 2 zeta omega dt (first
#: order in dt). At t_c / 50 it reaches 1.2 % for zeta = 0.3; at t_c / 200 it is < 0.1 %.
DASHPOT_STEPS = 200


@pytest.mark.parametrize("zeta", [0.1, 0.3])
@pytest.mark.parametrize("r1,r2,rho1,rho2", PAIRS)
def test_restitution_ball_ball(dim, zeta, r1, r2, rho1, rho2):
    """Normal dashpot (dp_mode 0): separation / approach speed = exp(-zeta pi /
    sqrt(1 - zeta^2)) within 1 %, with c = 2 zeta sqrt(m_eff kn)."""
    e = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))
    assert gr.restitution(zeta) == pytest.approx(e, rel=1e-12)
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=0.0, dp_nratio=zeta, dp_mode=0)
    out = head_on(dim, r1, r2, rho1, rho2, 0.2, model, dt_per_tc=DASHPOT_STEPS)
    assert out["v_out"] / out["v_in"] == pytest.approx(e, rel=1e-2)


@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.3])
def test_restitution_ball_facet(dim, zeta):
    """A ball thrown at a floor facet (no gravity): restitution from the same formula
    with m_eff = m and the ball-facet kn; contact duration pi sqrt(m / kn)."""
    e = math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=0.0, dp_nratio=zeta, dp_mode=0)
    out = head_on(dim, R, None, RHO, None, 0.2, model, dt_per_tc=DASHPOT_STEPS, facet=True)
    assert out["v_out"] / out["v_in"] == pytest.approx(e, rel=1e-2)
    if zeta == 0.0:
        assert out["t_out"] - out["t_in"] == pytest.approx(out["t_c"], rel=1e-2)
        assert out["ke1"] == pytest.approx(out["ke0"], rel=1e-4)


# ---------------------------------------------------------------------- statics on facets
def floor_facets(dim, kind, half=0.1):
    """A horizontal floor (z = 0 on the last axis) made so that the point below the origin
    is inside one facet ("one_facet"), on a seam between two ("seam": two segments
    meeting there in 2D, the diagonal of a two-triangle square in 3D) or at a vertex
    shared by four triangles ("fan", 3D)."""
    h = half
    if dim == 2:
        if kind == "one_facet":
            return [[[-h, 0.0], [h, 0.0]]]
        return [[[-h, 0.0], [0.0, 0.0]], [[0.0, 0.0], [h, 0.0]]]
    corners = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]], dtype=float)
    if kind == "one_facet":
        return [[[-h, -h, 0], [3 * h, -h, 0], [-h, 3 * h, 0]]]
    if kind == "seam":
        a, b, c, d = corners
        return [[a, b, c], [a, c, d]]
    o = np.zeros(3)
    return [[corners[k], corners[(k + 1) % 4], o] for k in range(4)]


@pytest.mark.parametrize("damping", ["dashpot", "local"])
@pytest.mark.parametrize("floor", ["one_facet", "seam", "fan"])
def test_resting_overlap(dim, floor, damping):
    """A ball settles on a floor under gravity with overlap m g / kn (ball-facet kn),
    whatever the floor's meshing under it (a seam or vertex must not double the force)."""
    if dim == 2 and floor == "fan":
        pytest.skip("a 2D floor has no vertex shared by more than two facets")
    scene = gr.Scene(dim=dim, domain=big_domain(dim, 0.5))
    x = np.zeros(dim)
    x[-1] = R
    scene.add_balls(x[None, :], radius=R, density=RHO)
    scene.add_wall(gr.Wall(floor_facets(dim, floor), name="floor"))
    if damping == "dashpot":
        model, alpha = gr.LinearModel(emod=EMOD, fric=MU, dp_nratio=0.5), 0.0
    else:
        model, alpha = gr.LinearModel(emod=EMOD, fric=MU), 0.7
    sim = gr.Simulation(scene, model, local_damping=alpha)
    sim.run(time=0.05)
    m = mass_of(R, RHO, dim)
    overlap = R - sim.balls.pos[0, -1]
    assert overlap == pytest.approx(m * G / kn_facet(R, dim), rel=1e-3)
    assert abs(sim.balls.vel[0, -1]) < 1e-6


# ---------------------------------------------------------------------- incline
def incline(dim, theta, frame):
    """Floor, gravity, downhill unit vector d and outward floor normal n_up.

    frame "gravity": a horizontal one-facet floor with gravity tilted by theta.
    frame "facet": real gravity and a floor tilted by theta, meshed so that the ball
    crosses a seam (2D: a vertex between two collinear segments; 3D: the diagonal of a
    two-triangle rectangle) at s = 5 mm down the slope.
    """
    s, c = math.sin(theta), math.cos(theta)
    if frame == "gravity":
        d = np.eye(dim)[0]
        n_up = np.eye(dim)[-1]
        gravity = G * (s * d - c * n_up)
        if dim == 2:
            facets = [[[-0.2, 0.0], [0.4, 0.0]]]
        else:
            facets = [[[-0.2, -0.5, 0.0], [-0.2, 0.5, 0.0], [0.9, 0.0, 0.0]]]
        return facets, gravity, d, n_up
    if dim == 2:
        d = np.array([c, -s])
        n_up = np.array([s, c])
        gravity = np.array([0.0, -G])
        facets = [[-0.145 * d, 0.005 * d], [0.005 * d, 0.155 * d]]
    else:
        d = np.array([c, 0.0, -s])
        n_up = np.array([s, 0.0, c])
        gravity = np.array([0.0, 0.0, -G])
        e_y = np.array([0.0, 1.0, 0.0])
        corner = -0.145 * d - 0.1 * e_y
        u, v = 0.3 * d, 0.2 * e_y
        facets = [[corner, corner + u, corner + u + v], [corner, corner + u + v, corner + v]]
    return facets, gravity, d, n_up


@pytest.mark.parametrize("frame", ["gravity", "facet"])
@pytest.mark.parametrize("regime", ["roll", "slide"])
def test_ball_on_incline(dim, regime, frame):
    """A ball on an incline of angle theta.

    Rolling without slip (Eq. (11)–Eq. (14) with the contact friction f): m a = m g sin(theta)
    - f, I dw/dt = f R, a = R dw/dt give a = g sin(theta) / (1 + beta) and
    f = beta m g sin(theta) / (1 + beta); this needs f <= mu m g cos(theta), i.e.
    tan(theta) <= mu (1 + beta) / beta. Beyond it the ball slides: a = g (sin - mu cos)
    and the friction spins it up at dw/dt = mu g cos(theta) / (beta R).
    """
    beta = beta_of(dim)
    limit = MU * (1.0 + beta) / beta
    tan_theta = 0.3 if regime == "roll" else 2.0
    assert (tan_theta < limit) == (regime == "roll")
    theta = math.atan(tan_theta)
    facets, gravity, d, n_up = incline(dim, theta, frame)
    m = mass_of(R, RHO, dim)
    kn = kn_facet(R, dim)
    delta0 = m * G * math.cos(theta) / kn              # start at the static overlap
    scene = gr.Scene(dim=dim, gravity=tuple(gravity), domain=big_domain(dim, 0.5))
    scene.add_balls(((R - delta0) * n_up)[None, :], radius=R, density=RHO)
    scene.add_wall(gr.Wall(facets, name="incline"))
    if regime == "roll":        # dashpots only damp the start-up transients (v_t -> 0)
        model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU, dp_nratio=0.3, dp_sratio=0.3)
    else:                       # a shear dashpot would add to mu F_n while sliding
        model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU, dp_nratio=0.3)
    sim = gr.Simulation(scene, model)
    axis = np.cross(as3(n_up), as3(d))                 # spin axis of rolling down d
    t_rec, s_rec, w_rec = [], [], []

    def watch(s):
        t_rec.append(s.time)
        s_rec.append(np.dot(s.balls.pos[0], d))
        w_rec.append(np.dot(spin3(s.balls.omega[0], dim), axis))

    sim.run(time=0.15, callback=watch)
    t, s_pos, w = map(np.array, (t_rec, s_rec, w_rec))
    fit = t > 0.03
    a_fit = 2.0 * np.polyfit(t[fit], s_pos[fit], 2)[0]
    alpha_fit = np.polyfit(t[fit], w[fit], 1)[0]
    sn, cs = math.sin(theta), math.cos(theta)
    if regime == "roll":
        a = G * sn / (1.0 + beta)
        assert a_fit == pytest.approx(a, rel=1e-2)
        assert alpha_fit == pytest.approx(a / R, rel=1e-2)
        v = sim.balls.vel[0]
        slip = as3(v) + np.cross(spin3(sim.balls.omega[0], dim), -R * as3(n_up))
        assert np.linalg.norm(slip) < 1e-2 * np.linalg.norm(v)      # omega R == v
    else:
        assert a_fit == pytest.approx(G * (sn - MU * cs), rel=1e-2)
        assert alpha_fit == pytest.approx(MU * G * cs / (beta * R), rel=1e-2)
    # it stays on the incline: the normal overlap is the static one
    overlap = R - np.dot(sim.balls.pos[0], n_up)
    assert overlap == pytest.approx(delta0, rel=1e-2)


# ---------------------------------------------------------------------- energy
def grid_balls(dim, shape, spacing, start, rng, r_lo, r_hi, jitter):
    idx = np.stack(np.meshgrid(*[np.arange(k) for k in shape], indexing="ij"), -1)
    pos = start + spacing * idx.reshape(-1, dim).astype(float)
    pos += rng.uniform(-jitter, jitter, pos.shape)
    radius = rng.uniform(r_lo, r_hi, pos.shape[0])
    return pos, radius


def test_elastic_box_conserves_energy(dim):
    """A closed box of 36 (2D) / 48 (3D) elastic, frictionless, polydisperse balls with
    random velocities, no gravity, dt = 0.05 sqrt(m_min / kn_max): kinetic + rotational
    + strain energy stays within 1e-3 of its initial value over 0.3 s."""
    rng = np.random.default_rng(7)
    if dim == 2:
        shape, hi = (6, 6), np.array([0.21, 0.21])
    else:
        shape, hi = (4, 4, 3), np.array([0.15, 0.15, 0.12])
    pos, radius = grid_balls(dim, shape, 0.032, 0.025, rng, 0.008, 0.012, 0.002)
    n = pos.shape[0]
    assert np.all(pos - radius[:, None] > 0) and np.all(pos + radius[:, None] < hi)
    vel = rng.normal(0.0, 0.3, (n, dim))
    omega = rng.normal(0.0, 5.0, n if dim == 2 else (n, 3))
    scene = gr.Scene(dim=dim, gravity=no_gravity(dim))
    scene.add_balls(pos, radius=radius, density=RHO, vel=vel, omega=omega)
    scene.add_wall(gr.walls.box(np.zeros(dim), hi, open_top=False))
    m_min = mass_of(radius.min(), RHO, dim)
    kn_max = max(kn_facet(radius.max(), dim), kn_pair(radius.max(), radius.max(), dim))
    dt = 0.05 * math.sqrt(m_min / kn_max)
    sim = gr.Simulation(scene, gr.LinearModel(emod=EMOD, kratio=1.0, fric=0.0), dt=dt)

    def total(s):
        e = s.energy()
        return e["kinetic"] + e["rotational"] + e["strain"]

    e0 = total(sim)
    drift, strain_seen = [], []

    def watch(s):
        drift.append(abs(total(s) - e0) / e0)
        strain_seen.append(s.energy()["strain"])

    sim.run(time=0.3, callback=watch, every=20)
    changed = np.linalg.norm(sim.balls.vel - vel, axis=1) > 0.05
    assert changed.mean() > 0.8                     # nearly every ball collided
    assert max(strain_seen) > 0.0
    assert max(drift) < 1e-3


def test_energy_ledger_closes_in_a_pile(dim):
    """A small pile dropped into a box with friction, both dashpots and local damping:
    stored + lost energy equals the initial energy (|residual_relative| < 5e-3), each loss
    is non-negative and never decreases.

    The residual is the time-discretisation error, second order in dt since the losses are
    booked by the trapezoidal rule: measured on this pile at t = 0.4 s it is 2.5e-3 (2D)
    and 1.9e-3 (3D) at safety 0.25, 9.0e-3 and 6.3e-3 at 0.5, so a timestep estimate
    twice too large fails here (tests/test_mutations.py).
    """
    rng = np.random.default_rng(3)
    if dim == 2:
        shape, hi = (3, 4), np.array([0.1, 0.3])
    else:
        shape, hi = (2, 2, 3), np.array([0.07, 0.07, 0.3])
    pos, radius = grid_balls(dim, shape, 0.025, 0.02, rng, 0.008, 0.01, 0.001)
    pos[:, -1] += 0.02
    scene = gr.Scene(dim=dim)
    scene.add_balls(pos, radius=radius, density=RHO,
                    vel=rng.normal(0.0, 0.2, pos.shape))
    scene.add_wall(gr.walls.box(np.zeros(dim), hi))
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU, dp_nratio=0.2, dp_sratio=0.2)
    sim = gr.Simulation(scene, model, local_damping=0.1, safety=0.25)
    keys = ("friction_loss", "dashpot_loss", "damping_loss")
    history = []
    sim.run(time=0.4, callback=lambda s: history.append(s.energy()), every=10)
    e = sim.energy()
    assert sim.ledger.initial["gravity"] - e["gravity"] > 0.0             # it fell
    for key in keys:
        series = np.array([h[key] for h in history])
        assert np.all(series >= 0.0), key
        assert np.all(np.diff(series) >= -1e-15 * max(series.max(), 1e-300)), key
        assert series[-1] > 0.0, key
    assert abs(e["residual_relative"]) < 5e-3


def test_construction_books_no_step(dim):
    """Building a Simulation evaluates the forces of t = 0 but runs no step: a sliding,
    damped contact present at t = 0 has lost nothing yet, and the ledger closes exactly."""
    n = line_of_centres(dim)
    t = tangent_of(n, dim)
    model = gr.LinearModel(emod=EMOD, kratio=1.0, fric=MU, dp_nratio=0.3, dp_sratio=0.3)
    sim, _ = pair_sim(dim, R_A, R_B, OVERLAP, vel=np.array([-0.25 * t, 0.25 * t + 0.1 * n]),
                      model=model, dt=DT_SHEAR)
    e = sim.energy()
    assert e["friction_loss"] == 0.0
    assert e["dashpot_loss"] == 0.0
    assert e["residual"] == 0.0


# ---------------------------------------------------------------------- law of motion
def test_free_fall_is_exact(dim):
    """Eq. (11) with only gravity: velocity Verlet integrates a constant acceleration
    exactly, v(t) = v0 + g t and x(t) = x0 + v0 t + g t^2 / 2 at every step."""
    g = np.zeros(dim)
    g[-1] = -G
    v0 = np.zeros(dim)
    v0[0] = 0.3
    scene = gr.Scene(dim=dim, domain=big_domain(dim))
    x0 = np.zeros(dim)
    scene.add_balls(x0[None, :], radius=R, density=RHO, vel=v0[None, :])
    sim = gr.Simulation(scene, gr.LinearModel(emod=EMOD, fric=MU), dt=1e-4)
    sim.run(steps=500)
    t = sim.time
    np.testing.assert_allclose(sim.balls.vel[0], v0 + g * t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sim.balls.pos[0], x0 + v0 * t + 0.5 * g * t * t,
                               rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("alpha", [0.2, 0.7])
def test_local_damping_fall(dim, alpha):
    """PFC local damping F_d = -alpha |F| sign(v), per component: under gravity alone a
    ball falls with acceleration g (1 - alpha); the force-free horizontal motion is not
    damped; the damping takes alpha of the potential energy released."""
    v0 = np.zeros(dim)
    v0[0] = 0.3
    scene = gr.Scene(dim=dim, domain=big_domain(dim))
    scene.add_balls(np.zeros((1, dim)), radius=R, density=RHO, vel=v0[None, :])
    sim = gr.Simulation(scene, gr.LinearModel(emod=EMOD, fric=MU), dt=1e-4,
                        local_damping=alpha)
    t_rec, v_rec = [], []

    def watch(s):
        t_rec.append(s.time)
        v_rec.append(s.balls.vel[0].copy())

    sim.run(steps=1000, callback=watch)
    t, v = np.array(t_rec), np.array(v_rec)
    late = t > 0.01
    slope = np.polyfit(t[late], v[late, -1], 1)[0]
    assert slope == pytest.approx(-G * (1.0 - alpha), rel=1e-6)
    np.testing.assert_allclose(v[:, 0], v0[0], rtol=1e-12)
    e = sim.energy()
    released = sim.ledger.initial["gravity"] - e["gravity"]
    assert e["damping_loss"] == pytest.approx(alpha * released, rel=1e-2)


def test_momentum_and_angular_momentum_conserved(dim):
    """A free cluster of frictional, damped, spinning balls colliding (no walls, no
    gravity): Eq. (10) applies equal and opposite forces at one contact point x_C, so the
    total momentum and the total angular momentum sum(m x cross v + I w) are conserved to
    round-off (velocity Verlet conserves both exactly for such forces)."""
    rng = np.random.default_rng(11)
    shape = (3, 3) if dim == 2 else (2, 2, 2)
    pos, radius = grid_balls(dim, shape, 0.0205, 0.05, rng, 0.008, 0.01, 0.0003)
    centre = pos.mean(axis=0)
    n = pos.shape[0]
    vel = -1.0 * (pos - centre) + rng.normal(0.0, 0.1, pos.shape)
    omega = rng.normal(0.0, 20.0, n if dim == 2 else (n, 3))
    scene = gr.Scene(dim=dim, gravity=no_gravity(dim), domain=big_domain(dim))
    scene.add_balls(pos, radius=radius, density=RHO, vel=vel, omega=omega)
    model = gr.LinearModel(emod=EMOD, kratio=1.5, fric=MU, dp_nratio=0.2, dp_sratio=0.2)
    sim = gr.Simulation(scene, model)
    b = sim.balls

    def momenta(s):
        b = s.balls
        p = (b.mass[:, None] * b.vel).sum(axis=0)
        lin = b.mass[:, None] * np.cross(as3(b.pos), as3(b.vel))
        spin = b.inertia[:, None] * np.array([spin3(w, dim) for w in b.omega])
        return p, lin.sum(axis=0) + spin.sum(axis=0), (np.abs(b.mass[:, None] * b.vel).sum()
                                                       , np.abs(lin).sum() + np.abs(spin).sum())

    p0, l0, (p_scale, l_scale) = momenta(sim)
    sim.run(time=0.03)
    p1, l1, _ = momenta(sim)
    assert sim.energy()["friction_loss"] > 0.0                      # contacts slid
    assert np.linalg.norm(b.vel - vel) > 0.1                         # and collided
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-10 * p_scale)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-10 * l_scale)
