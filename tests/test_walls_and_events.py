"""Prescribed wall motion, wall removal, fixity and scene events, with their energy."""
import numpy as np
import pytest

import granular as gr

R = 0.005
RHO = 1600.0


@pytest.fixture(params=[2, 3], ids=["2d", "3d"])
def dim(request):
    return request.param


def row_of_balls(dim, n=4, gap=1.001):
    """Balls in a row along x starting near x = 0, no gravity."""
    x = R + 0.0005 + np.arange(n) * 2 * R * gap
    pos = np.zeros((n, dim))
    pos[:, 0] = x
    pos[:, 1:] = 0.05
    return pos


def test_piston_work_enters_the_ledger(dim):
    """A wall pushed at constant speed into a row of balls: its work is booked."""
    scene = gr.Scene(dim=dim, gravity=np.zeros(dim), domain=(np.full(dim, -1.0),
                                                           np.full(dim, 1.0)))
    scene.add_balls(row_of_balls(dim), R, density=RHO)
    x_piston = row_of_balls(dim)[-1, 0] + R + 0.001
    lo = (0.0,) if dim == 2 else (0.0, 0.0)
    hi = (0.1,) if dim == 2 else (0.1, 0.1)
    v = np.zeros(dim)
    v[0] = -0.05
    scene.add_wall(gr.walls.baffle(0.0, lo, hi, name="fixed"))
    scene.add_wall(gr.walls.baffle(x_piston, lo, hi, velocity=v, name="piston"))
    model = gr.LinearModel(kn=2e3, fric=0.3, dp_nratio=0.2)
    sim = gr.Simulation(scene, model, safety=0.2)
    sim.run(time=0.1)
    e = sim.energy()
    assert e["wall_work"] > 0
    assert e["strain"] > 0                      # the row is squeezed
    assert abs(e["residual_relative"]) < 1e-2
    # the piston moved as prescribed
    assert sim.walls.facets[sim.walls.facet_wall == 1][..., 0].max() == pytest.approx(
        x_piston + v[0] * sim.time, rel=1e-9)


def test_baffle_removed_at_time_releases_the_column(dim):
    g = np.zeros(dim)
    g[0], g[-1] = 3.0, -9.0                       # the floor slopes towards the baffle
    scene = gr.Scene(dim=dim, gravity=g)
    pos = row_of_balls(dim, n=3)
    pos[:, -1] = R * 1.001
    scene.add_balls(pos, R, density=RHO)
    lo = np.zeros(dim)
    hi = np.full(dim, 0.2)
    scene.add_wall(gr.walls.box(lo, hi))
    x_b = pos[-1, 0] + R + 0.0002
    span_lo = (0.0,) if dim == 2 else (0.0, 0.0)
    span_hi = (0.2,) if dim == 2 else (0.2, 0.2)
    scene.add_wall(gr.walls.baffle(x_b, span_lo, span_hi, remove_at=0.05))
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e3, fric=0.3, dp_nratio=0.3))
    crossed_early = []
    sim.run(time=0.049, callback=lambda s: crossed_early.append(s.balls.pos[:, 0].max() > x_b))
    assert not any(crossed_early)
    assert sim.walls.on[1]
    sim.run(time=0.3)
    assert not sim.walls.on[1]
    assert sim.balls.pos[:, 0].max() > x_b + R
    assert abs(sim.energy()["residual_relative"]) < 2e-2


def test_lifted_baffle_moves_up_then_is_removed_by_an_event(dim):
    scene = gr.Scene(dim=dim)
    pos = row_of_balls(dim, n=2)
    pos[:, -1] = R * 1.001
    scene.add_balls(pos, R, density=RHO)
    scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.2)))
    span_lo = (0.0,) if dim == 2 else (0.0, 0.0)
    span_hi = (0.1,) if dim == 2 else (0.2, 0.1)
    scene.add_wall(gr.walls.baffle(0.05, span_lo, span_hi, velocity=gr.walls.lift(0.5, dim)))
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e3, fric=0.3))
    fired = []
    sim.at(0.03, lambda s: (fired.append(s.time), s.remove_wall(1)))
    sim.run(time=0.02)
    bottom = sim.walls.facets[sim.walls.facet_wall == 1][..., -1].min()
    assert bottom == pytest.approx(0.5 * sim.time, rel=1e-6)
    sim.run(time=0.02)
    assert len(fired) == 1 and fired[0] == pytest.approx(0.03, abs=sim.dt)
    assert not sim.walls.on[1]


def test_wall_velocity_can_be_a_function_of_time(dim):
    scene = gr.Scene(dim=dim, gravity=np.zeros(dim))
    scene.add_balls(row_of_balls(dim, n=1) + 0.05, R, density=RHO)
    speed = np.zeros(dim)
    speed[-1] = 0.1
    wall = gr.Wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.2)).facets,
                   velocity=lambda t: speed * np.cos(20 * t))
    scene.add_wall(wall)
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e3))
    z0 = sim.walls.facets[..., -1].min()
    sim.run(time=0.1)
    # displacement = integral of 0.1 cos(20 t) dt = 0.1 sin(20 t) / 20 (first-order sum)
    expected = 0.1 * np.sin(20 * sim.time) / 20
    assert sim.walls.facets[..., -1].min() - z0 == pytest.approx(expected, rel=2e-2)


def test_fixed_ball_keeps_its_velocity_and_its_work_is_booked(dim):
    scene = gr.Scene(dim=dim, gravity=np.zeros(dim), domain=(np.full(dim, -1.0),
                                                           np.full(dim, 1.0)))
    pos = row_of_balls(dim, n=2)
    v = np.zeros((2, dim))
    v[0, 0] = 0.3
    scene.add_balls(pos, R, density=RHO, vel=v, fixed=[True, False])
    sim = gr.Simulation(scene, gr.LinearModel(kn=2e3, fric=0.3))
    sim.run(time=0.05)
    np.testing.assert_array_equal(sim.balls.vel[0], v[0])
    e = sim.energy()
    assert sim.balls.vel[1, 0] > 0.3                     # the free ball was hit and flew off
    assert e["fixity_work"] > 0
    # the work of holding the driver's velocity is what the free ball took away
    free_ke = 0.5 * sim.balls.mass[1] * np.sum(sim.balls.vel[1] ** 2)
    assert e["fixity_work"] == pytest.approx(free_ke + e["strain"], rel=1e-2)
    assert abs(e["residual_relative"]) < 1e-2


def test_progress_bar_and_callbacks(dim, capsys):
    scene = gr.Scene(dim=dim)
    scene.add_balls(row_of_balls(dim, n=1) + 0.02, R, density=RHO)
    scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.2)))
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e4, dp_nratio=0.5))
    seen = []
    done = sim.run(steps=250, progress=True, callback=lambda s: seen.append(s.steps), every=50)
    assert done == 250 and seen == [50, 100, 150, 200, 250]
    assert "250" in capsys.readouterr().err
    assert sim.run(steps=100, callback=lambda s: s.steps >= sim.steps) == 1  # stop early


def test_interrupt_stops_between_cycles(dim):
    """SIGINT during a run ends it after a complete cycle: state of one instant kept."""
    import os
    import signal
    scene = gr.Scene(dim=dim)
    scene.add_balls(row_of_balls(dim, n=3) + 0.02, R, density=RHO)
    scene.add_wall(gr.walls.box(np.zeros(dim), np.full(dim, 0.2)))
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e4, fric=0.3, dp_nratio=0.3))

    def poke(s):
        if s.steps == 40:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        sim.run(steps=1000, callback=poke)
    assert sim.steps == 40
    e = sim.energy()
    assert abs(e["residual_relative"]) < 1e-2
    assert sim.run(steps=10) == 10                       # it can be continued


def test_energy_has_every_channel(dim):
    from granular.cycle import ENERGY_KEYS
    scene = gr.Scene(dim=dim)
    scene.add_balls(row_of_balls(dim, n=1) + 0.02, R, density=RHO)
    sim = gr.Simulation(scene, gr.LinearModel(kn=5e4))
    assert tuple(sim.energy()) == ENERGY_KEYS
