"""The restitution of one dashpot contact over the phases of the step grid (not CI).

    python benchmarks/restitution_phases.py

Two of Table 1's 4 mm balls meet head on at 1 m/s with a normal dashpot set for e = 0.2, no
friction, no walls. The starting gap is moved through one step's travel in ``--phases``
equal parts, so the contact begins at every point of a step; for each ``safety`` the
smallest, median and largest restitution are printed. Docs: concepts/damping.md.
"""
import argparse
import os
import statistics
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import granular as gr  # noqa: E402

R, RHO, SPEED = 0.004, 1600.0, 1.0


def restitution(dim, safety, phase, zeta):
    model = gr.LinearModel(emod=1e6, kratio=1.0, dp_nratio=zeta)
    v = np.zeros((2, dim))
    v[:, 0] = 0.5 * SPEED, -0.5 * SPEED
    probe = gr.Simulation(_pair(dim, 2.5 * R, v), model, safety=safety)
    gap = (phase + 1e-3) * SPEED * probe.dt                 # the contact starts `phase` into a step
    sim = gr.Simulation(_pair(dim, 2 * R + gap, v), model, safety=safety)
    sim.run(time=0.01, callback=lambda s: s.balls.pos[1, 0] - s.balls.pos[0, 0] > 2 * R + 2 * gap)
    return (sim.balls.vel[1, 0] - sim.balls.vel[0, 0]) / SPEED


def _pair(dim, distance, v):
    scene = gr.Scene(dim, gravity=np.zeros(dim))
    x = np.zeros((2, dim))
    x[1, 0] = distance
    scene.add_balls(x, R, density=RHO, vel=v)
    return scene


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--phases", type=int, default=20)
    p.add_argument("--safety", type=float, nargs="+", default=[1.0, 0.5, 0.25, 0.1])
    args = p.parse_args()
    zeta = -np.log(0.2) / np.sqrt(np.pi**2 + np.log(0.2) ** 2)      # e = 0.2
    print(f"e = {gr.restitution(zeta):.3f} nominal (zeta = {zeta:.4f}); {args.phases} phases")
    for safety in args.safety:
        row = []
        for dim in (2, 3):
            e = [restitution(dim, safety, k / args.phases, zeta) for k in range(args.phases)]
            row.append(f"{dim}D {min(e):.3f}-{max(e):.3f} (median {statistics.median(e):.3f})")
        print(f"safety {safety:5.2f}: " + ";  ".join(row))


if __name__ == "__main__":
    main()
