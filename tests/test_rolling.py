"""Rolling resistance (PFC rrlinear): the rolling moment is capped at mu_r R_eff F_n.

Analytic checks for a ball on a floor or an incline (a wall facet, so R_eff = R):

* rolling on a floor with the rolling moment at its cap decelerates at
  mu_r g / (1 + beta): m a = -f (Eq. (11)), I alpha = f R - M* (Eq. (13) without its
  gyroscopic terms, a ball's moments of inertia being equal), a = alpha R, with
  I = beta m R^2 of Eq. (14);
* on an incline a ball held by rolling resistance alone stays put while
  tan(theta) < mu_r, and above it rolls down at g (sin - mu_r cos) / (1 + beta).
"""
import math

import numpy as np
import pytest

import granular as gr

R = 0.01
RHO = 1600.0
G = 9.81


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


def beta(dim):
    return 0.5 if dim == 2 else 0.4


def ball_on_floor(dim, mu_r, gravity, vel=None, omega=None, fric=0.8):
    scene = gr.Scene(dim=dim, gravity=gravity)
    p = [0.5, R] if dim == 2 else [0.5, 0.5, R]
    scene.add_balls([p], R, density=RHO, vel=None if vel is None else [vel],
                    omega=None if omega is None else [omega])
    scene.add_wall(gr.walls.box(np.zeros(dim), np.ones(dim)))
    model = gr.LinearModel(kn=2e5, kratio=1.0, fric=fric, dp_nratio=0.3, dp_sratio=0.3,
                           rr_fric=mu_r)
    return gr.Simulation(scene, model, safety=0.2)


def settle(sim, steps=3000):
    """Let the ball sink to its resting overlap first (gravity on, no motion)."""
    sim.run(steps=steps)


def test_rolling_ball_decelerates_at_mu_r_g_over_one_plus_beta(dim):
    mu_r = 0.1
    g = (0.0, -G) if dim == 2 else (0.0, 0.0, -G)
    sim = ball_on_floor(dim, mu_r, g)
    settle(sim)
    v0 = 0.5
    # Start in pure rolling: v = -w x r; in 2D w = -v / R, in 3D w_y = v / R for v along x.
    sim.balls.vel[0, 0] = v0
    if dim == 2:
        sim.balls.omega[0] = -v0 / R
    else:
        sim.balls.omega[0, 1] = v0 / R
    samples = []
    sim.run(steps=200)                                  # let the rolling spring saturate
    for _ in range(20):
        sim.run(steps=50)
        samples.append((sim.time, sim.balls.vel[0, 0]))
    t, v = np.array(samples).T
    a = np.polyfit(t, v, 1)[0]
    expected = -mu_r * G / (1.0 + beta(dim))
    assert a == pytest.approx(expected, rel=0.02)
    w = sim.balls.omega[0] if dim == 2 else sim.balls.omega[0, 1]
    # Still rolling, not sliding: the contact point (arm R - delta/2) moves far slower
    # than the ball (sliding would make them differ by a sizeable fraction of v).
    assert abs(abs(w) * R - sim.balls.vel[0, 0]) < 2e-3 * v0


def test_without_rolling_resistance_the_ball_keeps_rolling(dim):
    g = (0.0, -G) if dim == 2 else (0.0, 0.0, -G)
    sim = ball_on_floor(dim, 0.0, g)
    settle(sim)
    sim.balls.vel[0, 0] = 0.5
    if dim == 2:
        sim.balls.omega[0] = -0.5 / R
    else:
        sim.balls.omega[0, 1] = 0.5 / R
    sim.run(steps=2000)
    assert sim.balls.vel[0, 0] == pytest.approx(0.5, rel=1e-3)


def tilted_gravity(dim, theta):
    """Gravity tilted by theta in the x-(vertical) plane: the floor is an incline."""
    g = np.zeros(dim)
    g[0] = G * math.sin(theta)
    g[-1] = -G * math.cos(theta)
    return tuple(g)


@pytest.mark.parametrize("ratio", [0.5, 0.9])
def test_rolling_resistance_holds_a_ball_below_tan_theta_mu_r(dim, ratio):
    mu_r = 0.2
    theta = math.atan(ratio * mu_r)
    sim = ball_on_floor(dim, mu_r, tilted_gravity(dim, theta))
    sim.run(steps=4000)
    x0, t0 = sim.balls.pos[0, 0], sim.time
    sim.run(steps=4000)
    span = sim.time - t0
    # Free rolling (no resistance) would cover 1/2 a T^2 with a = g sin / (1 + beta).
    a_free = G * math.sin(theta) / (1.0 + beta(dim))
    assert abs(sim.balls.pos[0, 0] - x0) < 1e-3 * 0.5 * a_free * span**2
    assert abs(sim.balls.vel[0, 0]) < 1e-3 * a_free * span


def test_above_tan_theta_mu_r_the_ball_rolls_down(dim):
    mu_r = 0.1
    theta = math.atan(2.5 * mu_r)
    sim = ball_on_floor(dim, mu_r, tilted_gravity(dim, theta))
    sim.run(steps=1500)
    samples = []
    for _ in range(20):
        sim.run(steps=60)
        samples.append((sim.time, sim.balls.vel[0, 0]))
    t, v = np.array(samples).T
    a = np.polyfit(t, v, 1)[0]
    expected = G * (math.sin(theta) - mu_r * math.cos(theta)) / (1.0 + beta(dim))
    assert a == pytest.approx(expected, rel=0.02)


def test_ledger_closes_with_rolling_resistance(dim):
    from granular.scenes import lattice_pile
    scene = lattice_pile(dim, 60 if dim == 2 else 40, seed=2)
    model = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.2, rr_fric=0.3)
    sim = gr.Simulation(scene, model, safety=0.25)
    sim.run(time=0.3)
    e = sim.energy()
    assert e["friction_loss"] > 0
    assert abs(e["residual_relative"]) < 1e-2


def test_rolling_moment_pair_is_equal_and_opposite(dim):
    """Two spinning balls in contact, no gravity: total angular momentum is conserved.

    Each ball obeys Eq. (12), M = dH/dt; the sum over both stays constant only if the
    moments of the contact force about the contact point, Eq. (10), and the rolling pair
    +M_r / -M_r cancel with the orbital part."""
    scene = gr.Scene(dim=dim, gravity=np.zeros(dim))
    d = 2 * R * 0.999
    pos = [[0.0, 0.0], [d, 0.0]] if dim == 2 else [[0, 0, 0], [d, 0, 0]]
    omega = [3.0, -1.0] if dim == 2 else [[0, 0, 3.0], [0, 1.0, -1.0]]
    scene.add_balls(pos, R, density=RHO, omega=omega)
    model = gr.LinearModel(kn=1e4, fric=0.5, rr_fric=0.4)
    sim = gr.Simulation(scene, model, max_initial_overlap=0.5)

    def angular_momentum(s):
        b = s.balls
        spin = b.inertia[:, None] * (b.angular if dim == 3 else b.angular)
        x = np.column_stack([b.pos, np.zeros(2)]) if dim == 2 else b.pos
        v = np.column_stack([b.vel, np.zeros(2)]) if dim == 2 else b.vel
        orbital = np.cross(x, b.mass[:, None] * v)
        total = orbital.sum(axis=0)
        if dim == 2:
            return total[2] + spin.sum()
        return total + spin.sum(axis=0)

    L0 = angular_momentum(sim)
    sim.run(steps=400)
    np.testing.assert_allclose(angular_momentum(sim), L0, atol=1e-12 * 1e3)
    # the rolling moment did act: the relative spin changed
    assert not np.allclose(sim.balls.angular, np.asarray(omega).reshape(2, -1))
