"""Deactivation of resting balls (granular.sleep): who sleeps, who wakes, and that a
sleeping region keeps its forces, its energy and its place."""
import numpy as np
import pytest

import granular as gr
from granular import walls
from granular.scenes.pile import lattice_pile
from granular.sleep import ASLEEP, AWAKE

MODEL = gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.3, rr_fric=0.3)


def _settled(dim, n=120, rule=True, settle=0.5, **kw):
    sim = gr.Simulation(lattice_pile(dim, n), MODEL, threads=1, deactivation=rule, **kw)
    sim.run(time=settle)
    return sim


def _force_from_contacts(sim):
    """Each ball's force and moment summed in plain numpy from the contact views (Eq. (10):
    body 2 gets +F, body 1 -F; moments -arm n x F on each side) plus gravity: an
    independent restatement of the gather."""
    b, c, f = sim.balls, sim.contacts.ball_ball, sim.contacts.ball_facet
    force = b.mass[:, None] * sim.gravity[None, :]
    force = force.copy()
    i, j = c.pairs[:, 0], c.pairs[:, 1]
    np.add.at(force, j, c.force)
    np.add.at(force, i, -c.force)
    ball = f.pairs[:, 0]
    np.add.at(force, ball, -f.force)                  # the view's force is on the wall
    return force


@pytest.mark.parametrize("dim", [2, 3])
def test_a_settled_pile_falls_asleep_and_keeps_its_place_and_energy(dim):
    awake = _settled(dim, rule=None)
    asleep = _settled(dim)
    assert np.mean(asleep.sleep.asleep) > 0.5
    held = asleep.balls.pos.copy()
    asleep.run(time=0.05)
    still = asleep.sleep.asleep
    assert np.all(asleep.balls.pos[still] == held[still])        # held, bit for bit
    assert np.all(asleep.balls.vel[still] == 0.0)
    # the deposit is the awake run's, to a small fraction of a radius
    r = awake.balls.radius.min()
    assert np.max(np.abs(asleep.balls.pos[:, -1] - awake.balls.pos[:, -1])) < 0.2 * r
    e = asleep.energy()
    assert abs(e["residual_relative"]) < 2e-2
    assert e["strain"] == pytest.approx(awake.energy()["strain"], rel=0.05)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_sleeping_balls_force_stays_whole_across_rebuilds(dim):
    sim = _settled(dim)
    sim.rebuild_neighbours()                                   # frozen pairs carried over
    sim.contact_forces()
    sim.complete_velocities()
    still = sim.sleep.asleep
    assert np.any(still)
    expected = _force_from_contacts(sim)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(sim.balls.force[still], expected[still], atol=1e-12 * scale)
    frozen = still[sim.contacts.ball_ball.pairs].all(axis=1) & sim.contacts.ball_ball.touching
    assert np.any(frozen) and np.all(np.any(sim.contacts.ball_ball.force[frozen] != 0, axis=1))


@pytest.mark.parametrize("dim", [2, 3])
def test_a_dropped_ball_wakes_the_pile_where_it_lands_and_comes_to_rest_on_top(dim):
    settled = _settled(dim, rule=None)
    balls, box = settled.balls, lattice_pile(dim, 120).walls[0]
    r = balls.radius.max()
    top = balls.pos[:, -1].max()
    drop = balls.pos[np.argmax(balls.pos[:, -1])].copy()
    drop[-1] = box.facets[..., -1].max() - 1.5 * r           # under the lid, at rest
    scene = gr.Scene(dim=dim)
    scene.add_balls(balls.pos, balls.radius, density=balls.density)
    scene.add_balls([drop], r, density=float(balls.density[0]))
    scene.add_wall(box)
    sim = gr.Simulation(scene, MODEL, threads=1, deactivation=True)
    fall = np.sqrt(2 * (drop[-1] - top) / 9.81)
    sim.run(time=0.8 * fall)                                   # the pile sleeps first
    before = sim.sleep.asleep[:-1].copy()
    assert np.mean(before) > 0.5 and not sim.sleep.asleep[-1]
    woken = np.zeros(len(sim.balls), dtype=bool)

    def watch(s):
        woken[:-1] |= before & ~s.sleep.asleep[:-1]

    sim.run(time=0.4 * fall + 0.05, callback=watch)
    near = np.linalg.norm((balls.pos - sim.balls.pos[-1])[:, :-1], axis=1) < 3 * r
    assert np.any(woken[:-1] & near)                          # the landing woke them
    assert np.mean(sim.sleep.asleep) > 0.3                     # the far side slept on
    assert sim.balls.pos[-1, -1] > top - r                     # on top, not through
    sim.run(time=0.3)
    assert np.all(np.isfinite(sim.balls.pos)) and sim.balls.pos[-1, -1] > top - r


def test_a_moving_wall_keeps_its_neighbours_awake_and_a_removed_one_wakes_all():
    sim = _settled(2)
    assert np.any(sim.sleep.asleep)
    sim.remove_wall(0)
    assert np.all(sim.sleep.state == AWAKE)
    scene = gr.Scene(dim=2)
    scene.add_balls([[0.05, 0.0041]], 0.004)
    scene.add_wall(walls.box((0.0, 0.0), (0.3, 0.1)))
    scene.add_wall(gr.Wall([[[0.0, 0.0], [0.3, 0.0]]], velocity=(0.001, 0.0)))
    belt = gr.Simulation(scene, MODEL, threads=1,
                         deactivation=gr.Deactivation(speed=0.01, after=0.01))
    belt.run(time=0.1)                                  # slower than the rest speed
    assert not belt.sleep.asleep[0]


def test_results_with_deactivation_do_not_depend_on_the_threads():
    runs = []
    for threads in (1, 2):
        sim = gr.Simulation(lattice_pile(3, 300), MODEL, threads=threads, deactivation=True)
        sim.run(time=0.35)
        runs.append((sim.balls.pos.copy(), sim.sleep.state.copy()))
    assert np.any(runs[0][1] == ASLEEP)
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])


def test_wake_and_leaving_balls_keep_the_states_in_step():
    sim = _settled(2, on_exit="remove")
    n = len(sim.balls)
    sim.sleep.wake(sim.balls.fixed, [0, 1])
    assert np.all(sim.sleep.state[[0, 1]] == AWAKE)
    keep = np.ones(n, dtype=bool)
    keep[0] = False
    sim.sleep.renumber(keep, sim.balls.fixed[keep])
    assert sim.sleep.state.shape == (n - 1,) and sim.sleep.held.shape == (n - 1,)


def test_deactivation_refuses_what_it_cannot_use():
    with pytest.raises(gr.InputError, match="speed"):
        gr.Deactivation(speed=-1.0)
    with pytest.raises(gr.InputError, match="after"):
        gr.Deactivation(after=float("nan"))
    with pytest.raises(gr.InputError, match="deactivation"):
        gr.Simulation(lattice_pile(2, 10), MODEL, deactivation="yes")
    weightless = gr.Scene(dim=2, gravity=(0.0, 0.0))
    weightless.add_balls([[0.1, 0.1]], 0.004)
    with pytest.raises(gr.InputError, match="gravity"):
        gr.Simulation(weightless, MODEL, deactivation=True)
    gr.Simulation(weightless, MODEL, deactivation=gr.Deactivation(speed=1e-3))
