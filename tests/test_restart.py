"""Restart files (granular.restart): N steps, save, load, N steps is bitwise 2N steps.

Checked in 2D and 3D with friction, rolling resistance, dashpots, local damping, walls that
move (a constant velocity and a lift), a wall removed by a pending event, balls leaving the
domain, clumps, a bonded cluster, Hertz-Mindlin and sleeping balls, on 1 and 2 threads, in
this process and in a fresh one; and the refusals: a user's event, a lambda wall motion, a
damaged, cut-short or foreign file, another format or version.
"""
import hashlib
import json
import os
import pathlib
import subprocess
import sys
import warnings

import numpy as np
import pytest

import granular as gr
from granular import restart
from granular.events import RemoveWall
from granular.scenes.pile import lattice_pile

pytestmark = pytest.mark.xdist_group("restart")


def digest(sim):
    """SHA-1 of the state the next cycle uses and of the ledger."""
    h = hashlib.sha1()
    b = sim.balls
    for a in (b.pos, b.vel, b.angular, b.force, b.torque_angular):
        h.update(np.ascontiguousarray(a).tobytes())
    e = sim.energy()
    h.update(np.array([e[k] for k in sorted(e)]).tobytes())
    h.update(np.array([sim.steps, sim.rebuilds, len(b), sim.time]).tobytes())
    if len(sim.clumps):
        h.update(sim.clumps.quat.tobytes())
    if len(sim.bonds):
        h.update(sim.bonds.mode.tobytes())
        h.update(sim.bonds.force.tobytes())
    return h.hexdigest()


def walls_scene(dim, threads=1):
    """Balls thrown in a box with a pushed baffle and a lifted one, the floor taken out by
    a pending event: balls fall out of the domain and are removed."""
    rng = np.random.default_rng(1)
    pos = np.array([[0.02 + 0.0135 * (k % 11), 0.015 + 0.0135 * (k // 11)] for k in range(44)])
    if dim == 3:
        pos = np.column_stack([pos[:, 0], np.full(len(pos), 0.05), pos[:, 1]])
    lo = np.full(dim, -0.05)
    lo[-1] = -0.002
    scene = gr.Scene(dim=dim, domain=(lo, np.full(dim, 0.3)))
    scene.add_balls(pos, radius=0.006, density=1600.0, vel=rng.normal(0.0, 0.3, (44, dim)))
    hi = (0.2, 0.2) if dim == 2 else (0.2, 0.1, 0.2)
    scene.add_wall(gr.walls.box(np.zeros(dim), hi))
    span = ((0.0,), (0.2,)) if dim == 2 else ((0.0, 0.0), (0.1, 0.2))
    scene.add_wall(gr.walls.baffle(0.195, *span, velocity=[-0.5] + [0.0] * (dim - 1),
                                   remove_at=0.03, name="pusher"))
    scene.add_wall(gr.walls.baffle(0.16, *span, velocity=gr.walls.lift(2.0, dim, 0.01),
                                   name="lifted"))
    model = gr.LinearModel(emod=2e6, fric=0.3, dp_nratio=0.2, dp_sratio=0.1, rr_fric=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = gr.Simulation(scene, model, on_exit="remove", local_damping=0.05,
                            threads=threads)
    sim.at(0.02, RemoveWall(0))
    return sim


def bodies_scene(dim):
    """A Hertz pile of balls, two clumps and a bonded cluster (3D) or balls and a
    cluster (2D), with sleeping off."""
    scene = lattice_pile(dim, 30, seed=2)
    top = scene.balls.pos[:, -1].max()
    centre = np.mean(scene.balls.pos[:, :-1], axis=0)
    if dim == 3:
        x, y = centre
        scene.add_clump([[x - 0.009, y, top + 0.02], [x - 0.003, y, top + 0.02]], 0.005,
                        1600.0)
        scene.add_clumps(gr.ClumpTemplate([[0.0, 0.0, 0.0], [0.0, 0.0, 0.007]], 0.005),
                         [[x + 0.009, y, top + 0.02]], density=1600.0)
    cluster = [np.r_[centre + 0.0105 * (k - 1), top + 0.06] for k in range(3)]
    scene.add_cluster(cluster, 0.005, 1600.0, bond=gr.ParallelBond(
        kn=1e9, ks=5e8, tensile=1e5, cohesion=1e5), gap=0.002)
    model = gr.HertzModel(shear_modulus=5e6, poisson=0.3, fric=0.4, restitution=0.5,
                          rr_fric=0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return gr.Simulation(scene, model)


def sleepy_scene(dim):
    model = gr.LinearModel(emod=1e6, fric=0.35, dp_nratio=0.3)
    return gr.Simulation(lattice_pile(dim, 40, seed=5), model, deactivation=True)


def continued(make, steps, tmp_path, fresh_process=False):
    """(digest after 2 x steps straight, digest after steps, save, load, steps)."""
    straight = make()
    straight.run(steps=2 * steps)
    first = make()
    first.run(steps=steps)
    path = first.save(tmp_path / "run.restart")
    if fresh_process:
        return digest(straight), _in_fresh_process(path, steps)
    again = gr.load(path)
    again.run(steps=steps)
    return digest(straight), digest(again)


def _in_fresh_process(path, steps):
    code = ("import sys, granular as gr; sys.path.insert(0, %r); from test_restart import "
            "digest; s = gr.load(%r); s.run(steps=%d); print(digest(s))"
            % (str(pathlib.Path(__file__).parent), str(path), steps))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ), timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout.split()[-1]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("threads", [1, 2])
def test_walls_events_exits_continue_bitwise(dim, threads, tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        straight, restarted = continued(lambda: walls_scene(dim, threads), 1200, tmp_path)
    assert straight == restarted
    sim = walls_scene(dim, threads)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.run(steps=2400)
    assert sim.removed and not sim.walls.on[0], "the scene must exercise exits and events"


@pytest.mark.parametrize("dim", [2, 3])
def test_clumps_clusters_hertz_continue_bitwise(dim, tmp_path):
    straight, restarted = continued(lambda: bodies_scene(dim), 500, tmp_path)
    assert straight == restarted


@pytest.mark.parametrize("dim", [2, 3])
def test_sleeping_balls_continue_bitwise(dim, tmp_path):
    straight, restarted = continued(lambda: sleepy_scene(dim), 1500, tmp_path)
    assert straight == restarted


@pytest.mark.slow
def test_a_fresh_process_continues_bitwise(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        straight, restarted = continued(lambda: walls_scene(3, 2), 700, tmp_path,
                                        fresh_process=True)
    assert straight == restarted


def test_the_file_keeps_time_steps_events_and_the_ledger(tmp_path):
    sim = walls_scene(2)
    sim.run(steps=100)
    again = gr.load(sim.save(tmp_path / "a.restart"))
    assert (again.time, again.steps, again.dt) == (sim.time, sim.steps, sim.dt)
    assert [(t, type(a), a.index) for t, a in again.events.pending] == [(0.02, RemoveWall, 0)]
    assert again.energy() == sim.energy()
    assert again.walls.velocity.tolist() == sim.walls.velocity.tolist()


def test_a_users_event_is_refused_with_the_fix(tmp_path):
    sim = walls_scene(2)
    sim.at(0.05, lambda s: None)
    with pytest.raises(gr.InputError, match=r"sim.at\(t, action\)"):
        sim.save(tmp_path / "a.restart")
    assert not (tmp_path / "a.restart").exists()
    sim.save(tmp_path / "a.restart", drop_user_events=True)
    assert len(sim.events.pending) == 2                      # the sim keeps its own
    assert len(gr.load(tmp_path / "a.restart").events.pending) == 1


def test_a_lambda_wall_motion_is_refused_with_the_fix(tmp_path):
    scene = lattice_pile(2, 10)
    scene.add_wall(gr.walls.baffle(0.0, (0.0,), (0.1,), velocity=lambda t: (0.0, 0.1)))
    sim = gr.Simulation(scene, gr.LinearModel(emod=1e6))
    with pytest.raises(gr.InputError, match="wall 1.*lift"):
        sim.save(tmp_path / "a.restart")


def test_a_killed_write_leaves_the_previous_file(tmp_path, monkeypatch):
    sim = walls_scene(2)
    path = sim.save(tmp_path / "a.restart")
    before = path.read_bytes()
    sim.run(steps=50)

    def killed(*args):
        raise KeyboardInterrupt("killed while writing")
    monkeypatch.setattr(os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        sim.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.restart"]


def test_damaged_foreign_and_other_version_files_are_refused(tmp_path):
    sim = walls_scene(2)
    data = sim.save(tmp_path / "a.restart").read_bytes()
    cut = tmp_path / "cut.restart"
    cut.write_bytes(data[:-100])
    with pytest.raises(gr.RestartError, match="damaged or cut short"):
        gr.load(cut)
    flipped = bytearray(data)
    flipped[-50] ^= 1
    (tmp_path / "flip.restart").write_bytes(bytes(flipped))
    with pytest.raises(gr.RestartError, match="damaged"):
        gr.load(tmp_path / "flip.restart")
    (tmp_path / "x.restart").write_text("hello")
    with pytest.raises(gr.RestartError, match="not a granular restart file"):
        gr.load(tmp_path / "x.restart")
    magic, header, payload = data.split(b"\n", 2)
    old = json.loads(header)
    old.update(format=0, granular="0.0.1")
    (tmp_path / "old.restart").write_bytes(magic + b"\n" + json.dumps(old).encode() + b"\n"
                                           + payload)
    with pytest.raises(gr.RestartError, match="granular 0.0.1"):
        gr.load(tmp_path / "old.restart")
    with pytest.raises(gr.InputError, match="not a file"):
        gr.load(tmp_path / "missing.restart")
    with pytest.raises(gr.InputError, match="threads"):
        gr.load(tmp_path / "a.restart", threads=0)
    with pytest.raises(gr.InputError, match="folder"):
        sim.save(tmp_path / "no" / "such" / "a.restart")


def test_kernels_are_stored_as_their_recipes_not_machine_code(tmp_path):
    sim = walls_scene(3)
    size = sim.save(tmp_path / "a.restart").stat().st_size
    assert size < 200_000                      # state of 44 balls, no compiled code
    assert restart.FORMAT == 1
