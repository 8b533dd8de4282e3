"""Fingerprints of small scenes, to show that a restructuring changes no result bit.

Runs a fixed set of scenes that between them use every feature of the engine (2D and 3D,
friction, rotation, rolling resistance, all dashpot modes, direct stiffnesses, local
damping, moving, removed and mesh walls, balls leaving the domain, scheduled events, a
packed and collapsed column) and prints one SHA-1 per scene over the final state
(positions, velocities, spins, forces, moments) and the energy ledger.

    python benchmarks/bitwise.py                 # this checkout
    PYTHONPATH=/path/to/other/checkout python benchmarks/bitwise.py

Two checkouts that print the same lines give bitwise the same results on these scenes.
"""
import hashlib
import os
import sys
import warnings

import numpy as np

import granular as gr
from granular.scenes.collapse import run_collapse
from granular.scenes.pile import lattice_pile


#: The ledger's channels hashed: those of the first fingerprints (a channel added since,
#: like ``bond_loss`` of the clusters, would change every fingerprint without any change
#: of the state).
LEDGER_KEYS = ("damping_loss", "dashpot_loss", "fixity_work", "friction_loss", "gravity",
               "kinetic", "removed", "residual", "residual_relative", "rotational", "strain",
               "wall_work")


def _digest(sim):
    h = hashlib.sha1()
    b = sim.balls
    for a in (b.pos, b.vel, b.angular, b.force, b.torque_angular):
        h.update(np.ascontiguousarray(a).tobytes())
    e = sim.energy()
    h.update(np.array([e[k] for k in LEDGER_KEYS]).tobytes())
    h.update(np.array([sim.steps, sim.rebuilds, len(b)]).tobytes())
    return h.hexdigest()[:16]


def pile(dim, steps=400, **model):
    scene = lattice_pile(dim, 60 if dim == 2 else 80, seed=3)
    sim = gr.Simulation(scene, gr.LinearModel(**model))
    sim.run(steps=steps)
    return sim


def damped_pile(dim):
    scene = lattice_pile(dim, 60 if dim == 2 else 80, seed=4)
    sim = gr.Simulation(scene, gr.LinearModel(emod=1e6, fric=0.4), local_damping=0.3)
    sim.run(steps=400)
    return sim


def moving_walls(dim):
    """A baffle pushed into a pile, then removed; an open-topped domain balls can leave."""
    rng = np.random.default_rng(1)
    n = 40
    pos = np.column_stack([rng.uniform(0.02, 0.18, n), rng.uniform(0.02, 0.1, n)]
                          + ([rng.uniform(0.02, 0.08, n)] if dim == 3 else []))
    if dim == 3:
        pos = pos[:, [0, 2, 1]]
    vel = rng.normal(0.0, 0.3, (n, dim))
    scene = gr.Scene(dim=dim, domain=(np.full(dim, -0.05), np.full(dim, 0.3)))
    keep = (np.abs(pos[:, 0] - 0.12) > 0.008) & (pos[:, 0] < 0.182)
    for i in range(n):                               # no two balls start overlapping
        for j in range(i):
            if keep[j] and np.linalg.norm(pos[i] - pos[j]) < 0.0125:
                keep[i] = False
    scene.add_balls(pos[keep], radius=0.006, density=1600.0, vel=vel[keep])
    hi = (0.2, 0.2) if dim == 2 else (0.2, 0.1, 0.2)
    scene.add_wall(gr.walls.box(np.zeros(dim), hi))
    span = ((0.0,), (0.2,)) if dim == 2 else ((0.0, 0.0), (0.1, 0.2))
    scene.add_wall(gr.walls.baffle(0.19, *span, velocity=[-0.5] + [0.0] * (dim - 1),
                                   remove_at=0.03, name="pusher"))
    scene.add_wall(gr.walls.baffle(0.12, *span, velocity=gr.walls.lift(2.0, dim, 0.01),
                                   name="lifted"))
    model = gr.LinearModel(emod=2e6, fric=0.3, dp_nratio=0.2, dp_sratio=0.1, dp_mode=3,
                           rr_fric=0.2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = gr.Simulation(scene, model, on_exit="remove")
        sim.at(0.02, lambda s: s.remove_wall(0))     # the floor goes: balls fall out
        sim.run(time=0.08)
    return sim


def collapse(dim):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim, _ = run_collapse(case=1, dim=dim, scale=3.0 if dim == 2 else 4.0, max_time=0.1)
    return sim


SCENES = {
    "pile 2D linear fric rot": lambda: pile(2, emod=1e6, fric=0.35),
    "pile 3D linear fric rot": lambda: pile(3, emod=1e6, fric=0.35),
    "pile 2D frictionless": lambda: pile(2, emod=1e6),
    "pile 3D kn/ks dashpots": lambda: pile(3, kn=2e4, ks=1e4, fric=0.3, dp_nratio=0.3,
                                           dp_sratio=0.2),
    "pile 2D dp_mode 1 rolling": lambda: pile(2, emod=1e6, fric=0.35, dp_nratio=0.4,
                                              dp_mode=1, rr_fric=0.5),
    "pile 3D dp_mode 2 rolling": lambda: pile(3, emod=1e6, fric=0.35, dp_sratio=0.4,
                                              dp_nratio=0.1, dp_mode=2, rr_fric=0.3),
    "pile 2D local damping": lambda: damped_pile(2),
    "pile 3D local damping": lambda: damped_pile(3),
    "walls 2D moving/removed/exits": lambda: moving_walls(2),
    "walls 3D moving/removed/exits": lambda: moving_walls(3),
    "collapse 2D case 1 (scale 3)": lambda: collapse(2),
    "collapse 3D case 1 (scale 4)": lambda: collapse(3),
}


def main():
    print(f"granular from {os.path.dirname(gr.__file__)}", file=sys.stderr)
    for name, make in SCENES.items():
        print(f"{_digest(make())}  {name}", flush=True)


if __name__ == "__main__":
    main()
