"""The demo job: balls poured into a 2D box settle; print the energy ledger, save a figure."""
import time

import numpy as np

from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..scenes.pile import lattice_pile


def pour_demo(dim=2, n=800, seed=0, figure="demo.png", sim_time=1.0, progress=False):
    """Run the pour demo; returns ``(sim, report)``. Writes ``figure`` unless it is None."""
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
                  particle_steps_per_s=len(sim.balls) * sim.steps / wall)
    if figure:
        from matplotlib.figure import Figure     # no pyplot: leaves the user's backend alone

        from ..viz import plot_balls
        disp = np.linalg.norm(sim.balls.pos - pos0, axis=1)
        fig = Figure(figsize=(7, 5))
        ax = fig.subplots()
        plot_balls(sim.balls.pos, sim.balls.radius, color=disp * 1e3, ax=ax,
                   walls=[sim.facets], label="displacement [mm]")
        ax.set_title(f"{len(sim.balls)} {'discs' if dim == 2 else 'spheres'} poured into a "
                     f"box, t = {sim.time:.2f} s")
        fig.tight_layout()
        fig.savefig(figure, dpi=120)
    return sim, report


def format_ledger(e):
    """The energy ledger as aligned text lines [J]."""
    rows = [(k, e[k]) for k in ("kinetic", "rotational", "gravity", "strain",
                                "friction_loss", "dashpot_loss", "damping_loss",
                                "wall_work", "fixity_work", "removed", "residual")]
    lines = [f"  {k:<15s} {v: .6e} J" for k, v in rows]
    lines.append(f"  {'residual/flow':<15s} {e['residual_relative']: .3e}")
    return "\n".join(lines)
