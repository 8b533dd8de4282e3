"""The ``granular demo`` job: balls poured into a box settle; the energy ledger.

:func:`pour_demo` runs it and returns the simulation and a report; :func:`demo_summary`
is the text the command prints. The figure is drawn by
:func:`granular.viz.figures.pour_figure`.
"""
import time

import numpy as np

from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..scenes.pile import lattice_pile


def pour_demo(dim=2, n=800, seed=0, sim_time=1.0, progress=False):
    """Pour ``n`` balls into a box and let them settle; returns ``(sim, report)``.

    Parameters
    ----------
    dim : {2, 3}
        Discs or spheres.
    n : int
        Number of balls.
    seed : int
        Seed of the balls' random radii and jitter.
    sim_time : float
        Simulated time [s].
    progress : bool
        Show a progress bar.

    Returns
    -------
    sim : granular.Simulation
        The pile at ``sim_time``.
    report : dict
        ``dim``, ``particles``, ``steps``, ``dt_s``, ``sim_time_s``, ``wall_s`` (the run's
        wall time [s], the Simulation's build included), ``particle_steps_per_s``,
        ``energy`` (the ledger, :meth:`granular.Simulation.energy`) and ``displacement``
        (n,) [m], each ball's distance from where it started.
    """
    scene = lattice_pile(dim, n, seed=seed)
    model = LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.2, dp_sratio=0.2)
    start = time.perf_counter()
    sim = Simulation(scene, model, local_damping=0.0)
    pos0 = sim.balls.pos.copy()
    sim.run(time=sim_time, progress=progress)
    wall = time.perf_counter() - start
    e = sim.energy()
    report = dict(dim=dim, particles=len(sim.balls), steps=sim.steps, dt_s=sim.dt,
                  sim_time_s=sim.time, wall_s=wall, energy=e,
                  particle_steps_per_s=len(sim.balls) * sim.steps / wall,
                  displacement=np.linalg.norm(sim.balls.pos - pos0, axis=1))
    return sim, report


def demo_summary(report):
    """The text ``granular demo`` prints for a :func:`pour_demo` report."""
    dim = report["dim"]
    return "\n".join([
        f"granular demo: {report['particles']} {'discs' if dim == 2 else 'spheres'} "
        f"poured into a box ({dim}D)",
        f"  steps {report['steps']}, dt {report['dt_s']:.3e} s, simulated "
        f"{report['sim_time_s']:.3f} s, wall {report['wall_s']:.1f} s "
        f"({report['particle_steps_per_s']:.3g} particle-steps/s)",
        "energy ledger:",
        format_ledger(report["energy"])])


def format_ledger(e):
    """The energy ledger as aligned text lines [J]."""
    rows = [(k, e[k]) for k in ("kinetic", "rotational", "gravity", "strain",
                                "friction_loss", "dashpot_loss", "damping_loss",
                                "wall_work", "fixity_work", "removed", "residual")]
    lines = [f"  {k:<15s} {v: .6e} J" for k, v in rows]
    lines.append(f"  {'residual/flow':<15s} {e['residual_relative']: .3e}")
    return "\n".join(lines)
