"""Long-run energy drift of an elastic scene, against the timestep.

A frictionless, undamped box of balls under gravity (:func:`granular.scenes.pile.lattice_pile`,
Table 1's modulus) loses nothing, so its ledger's residual is the drift of its total energy.
Each run takes ``--steps`` cycles (default 1e5) at ``safety`` 1.0, 0.5, 0.25 and 0.1, for
several packing seeds; the table gives the drift at the end over the energy that flowed
(``residual_relative``: here gravity's release, which the balls keep as motion), per seed,
the root mean square over the seeds, the largest magnitude seen during the runs (sampled
every 1 % of the run) and the wall time of one run.

The second table is the cause: one elastic collision (a head-on pair, a ball on the floor)
at 0.5 m/s, started at ``--phases`` offsets across one step, its energy error after the
rebound (mean and standard deviation over the offsets). The step grid cuts the contact's
start and end at a random point of a step; each collision gains or loses up to about
(dt / t_c)^2 of its energy, with a mean near zero, so a long run's energy wanders as a
random walk, sqrt(collisions) x that.

    python benchmarks/energy_drift.py                  # 2D and 3D, 49 balls, 3 seeds
    python benchmarks/energy_drift.py --dims 2 --steps 20000 --seeds 2
"""
import argparse
import time

import numpy as np

import granular as gr
from granular.scenes.pile import lattice_pile

SAFETIES = (1.0, 0.5, 0.25, 0.1)
MODEL = gr.LinearModel(emod=1e6)                 # Table 1's E*, frictionless, no dashpot
RADIUS, SPEED = 0.004, 0.5


def drift_run(dim, safety, steps, seed, n=49, samples=100):
    """One box: (dt, drift at the end, largest |drift| seen, wall seconds)."""
    sim = gr.Simulation(lattice_pile(dim, n, seed=seed), MODEL, safety=safety)
    worst = 0.0
    t0 = time.perf_counter()
    for _ in range(samples):
        sim.run(steps=steps // samples)
        worst = max(worst, abs(sim.energy()["residual_relative"]))
    wall = time.perf_counter() - t0
    return sim.dt, sim.energy()["residual_relative"], worst, wall


def drift_table(dims, steps, seeds):
    print(f"## Drift of the total energy over {steps:,} steps ({len(seeds)} seeds)\n")
    print("| dim | safety | dt [s] | drift per seed | rms | largest seen | wall s per run |")
    print("|---|---|---|---|---|---|---|")
    for dim in dims:
        for safety in SAFETIES:
            runs = [drift_run(dim, safety, steps, s) for s in seeds]
            drift = np.array([r[1] for r in runs])
            per_seed = " ".join(f"{d:+.1e}" for d in drift)
            print(f"| {dim}D | {safety:g} | {runs[0][0]:.2e} | {per_seed} | "
                  f"{np.sqrt(np.mean(drift ** 2)):.1e} | {max(r[2] for r in runs):.1e} | "
                  f"{np.mean([r[3] for r in runs]):.1f} |", flush=True)
    print()


def collision(dim, safety, phase, wall):
    """Energy error of one elastic collision started ``phase`` of a step off the grid."""
    scene = gr.Scene(dim=dim, gravity=np.zeros(dim), domain=(-np.ones(dim), np.ones(dim)))
    if wall:
        x = np.zeros(dim)
        x[-1] = RADIUS + 0.002
        v = np.zeros(dim)
        v[-1] = -SPEED
        scene.add_balls([x], radius=RADIUS, density=1600.0, vel=[v])
        scene.add_wall(gr.walls.box(np.r_[np.full(dim - 1, -0.5), 0.0], np.full(dim, 0.5)))
        axis, sign = dim - 1, -1.0
    else:
        x = np.zeros((2, dim))
        x[1, 0] = 2 * RADIUS + 0.002
        v = np.zeros((2, dim))
        v[:, 0] = 0.5 * SPEED, -0.5 * SPEED
        scene.add_balls(x, radius=RADIUS, density=1600.0, vel=v)
        axis, sign = 0, 1.0
    sim = gr.Simulation(scene, MODEL, safety=safety)
    sim.balls.pos[0, axis] += sign * phase * SPEED * sim.dt
    e0 = sim.energy()["kinetic"]
    touching = sim.contacts.ball_facet.touching if wall else sim.contacts.ball_ball.touching
    while sign * sim.balls.vel[0, axis] > 0 or touching.any():
        sim.run(steps=1)
        c = sim.contacts
        touching = c.ball_facet.touching if wall else c.ball_ball.touching
    return sim.energy()["kinetic"] / e0 - 1.0


def collision_table(dims, phases):
    print(f"## Energy error of one elastic collision at {SPEED} m/s "
          f"(mean / std over {phases} offsets in a step)\n")
    print("| dim | safety | pair | ball on the floor |")
    print("|---|---|---|---|")
    offsets = (np.arange(phases) + 0.5) / phases
    for dim in dims:
        for safety in SAFETIES:
            cells = []
            for wall in (False, True):
                e = np.array([collision(dim, safety, p, wall) for p in offsets])
                cells.append(f"{e.mean():+.1e} / {e.std():.1e}")
            print(f"| {dim}D | {safety:g} | " + " | ".join(cells) + " |", flush=True)
    print()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dims", default="2,3", help="dimensions, comma-separated")
    parser.add_argument("--steps", type=int, default=100_000, help="cycles per run")
    parser.add_argument("--seeds", type=int, default=3, help="packing seeds per setting")
    parser.add_argument("--phases", type=int, default=20, help="offsets per collision")
    args = parser.parse_args()
    dims = [int(d) for d in args.dims.split(",")]
    collision_table(dims, args.phases)
    drift_table(dims, args.steps, range(args.seeds))


if __name__ == "__main__":
    main()
