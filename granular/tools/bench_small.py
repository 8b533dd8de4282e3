"""``granular bench --small``: the cost of a cycle on the 2D main job, where overhead shows.

The main job (``granular collapse``: case 1 in 2D, about 500 discs) is small enough that
what a cycle spends outside its kernels (the Python of the stages, the calls into
compiled code) weighs as much as the kernels. This times its cycles from the settled
column with baffle 1 withdrawn, on one thread: the whole cycle, and the kernels alone
(the same calls in a row on the same state), in nanoseconds per particle-step, medians of
``repeats`` runs. LAMMPS ran a 508-disc column at about 105 ns per particle-step on the
machine issue 13 was measured on; :data:`LAMMPS_NS` keeps that figure for the report.
"""
import statistics
import time
import warnings

from ..cycle import Simulation
from ..scenes.collapse import CALIBRATED, column_scene, default_model

#: LAMMPS (Debian's ``lammps``) on a 508-disc column, ns per particle-step (issue 13).
LAMMPS_NS = 105.0


def main_job(case=1, dim=2, threads=1):
    """The main job's Simulation just after baffle 1 is withdrawn."""
    scene, _ = column_scene(case, dim)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")              # the settled column's own overlaps
        sim = Simulation(scene, default_model(**CALIBRATED), max_initial_overlap=0.5,
                         threads=threads)
    sim.remove_wall(1)
    return sim


def _kernels_once(sim):
    """One cycle's compiled calls in a row, without the stages' Python around them (and
    the neighbour rebuild when one is due, as the cycle does): the state advances as in
    :meth:`Simulation.cycle`, the ledger is not booked."""
    arrays = sim.balls.arrays()
    motion, forces = sim.motion, sim.forces
    _, _, sim.neighbours.moved = motion.kick_and_drift(arrays, motion.local_damping, sim.dt,
                                                       sim.neighbours.pos_at_build)
    if sim.neighbours.due(sim.walls.moved):
        sim.rebuild_neighbours()
        arrays = sim.balls.arrays()
    pairs, facets = sim.ball_contacts.packed, sim.facet_contacts.packed
    forces.ball_ball(arrays, pairs, forces.record, sim.dt)
    forces.ball_facet(arrays, facets, sim.walls.arrays(), forces.record, sim.dt)
    motion.gather(arrays, sim.gravity, pairs, facets)
    motion.kick(arrays, motion.local_damping, 0.5 * sim.dt, sim.dt)


def run_small(steps=2000, repeats=3, echo=None):
    """ns per particle-step of the main job's cycles and of its kernels alone; returns
    ``dict(balls, cycle_ns, kernels_ns, lammps_ns)`` (medians)."""
    echo = echo or (lambda *_: None)
    sim, bare = main_job(), main_job()               # the same start, one run each way
    sim.run(steps=20)                                # compiled, moving
    bare.run(steps=20)
    n = len(sim.balls)
    cycle, kernels = [], []
    for _ in range(repeats):                         # alternated
        t = time.perf_counter()
        sim.run(steps=steps)
        cycle.append((time.perf_counter() - t) / (steps * n) * 1e9)
        t = time.perf_counter()
        for _ in range(steps):
            _kernels_once(bare)
        kernels.append((time.perf_counter() - t) / (steps * n) * 1e9)
    out = dict(balls=n, cycle_ns=statistics.median(cycle),
               kernels_ns=statistics.median(kernels), lammps_ns=LAMMPS_NS)
    echo(f"granular bench --small: the main job (case 1, 2D), {n} discs, 1 thread, "
         f"{steps} cycles x {repeats} after baffle 1 is withdrawn")
    echo(f"  whole cycle     {out['cycle_ns']:6.0f} ns per particle-step "
         f"({out['cycle_ns'] * n / 1e3:.0f} us per cycle; runs "
         f"{', '.join(f'{x:.0f}' for x in cycle)})")
    echo(f"  kernels alone   {out['kernels_ns']:6.0f} ns per particle-step "
         f"(with the rebuilds; the rest, {out['cycle_ns'] - out['kernels_ns']:.0f}, is "
         "the stages' Python)")
    echo(f"  LAMMPS          {LAMMPS_NS:6.0f} ns per particle-step (508 discs; issue 13)")
    return out
