"""What deactivation of resting balls gains, and what it changes (not CI).

    python benchmarks/deactivation.py                    # 3D case 1, radii x2, seeds 0-2
    python benchmarks/deactivation.py --scale 1 --seeds 0

For each packing seed the collapse runs to rest twice, always awake and with
``deactivation=True`` (:mod:`granular.sleep`), alternated; the deposits (H, L, angle)
are printed side by side with their differences, beside the seed-to-seed scatter of the
awake runs. Then a settled pile is run for ``--pile-time`` seconds both ways. Wall times
are on one thread; figures depend on the machine.
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from granular import Deactivation, LinearModel, Simulation  # noqa: E402
from granular.scenes.collapse import run_collapse  # noqa: E402
from granular.scenes.pile import lattice_pile  # noqa: E402

QUANTITIES = (("height_mm", "H"), ("length_mm", "L"), ("angle_deg", "angle"))


def _rule(args):
    return Deactivation(speed=args.speed, after=args.after)


def collapse(case, dim, scale, seed, deactivation):
    _, r = run_collapse(case=case, dim=dim, scale=scale, seed=seed, threads=1,
                        deactivation=deactivation)
    return r


def deposits(args):
    rows = []
    for seed in args.seeds:
        pair = {}
        for label, rule in (("awake", None), ("asleep", _rule(args))):
            r = collapse(args.case, args.dim, args.scale, seed, rule)
            pair[label] = r
            print(f"seed {seed} {label:6s}: " + ", ".join(
                f"{name} {r[key]:.1f}" for key, name in QUANTITIES)
                + f"; rest at {r['sim_time_s']:.2f} s, {r['steps']} steps, "
                  f"wall {r['wall_s']:.1f} s, residual {r['energy_residual']:.1e}", flush=True)
        rows.append(pair)
    print(f"\ncase {args.case}, {args.dim}D, radii x{args.scale:g}, "
          f"{rows[0]['awake']['particles']} balls:")
    for key, name in QUANTITIES:
        diff = [p["asleep"][key] - p["awake"][key] for p in rows]
        awake = [p["awake"][key] for p in rows]
        scatter = statistics.stdev(awake) if len(awake) > 1 else float("nan")
        print(f"  {name:5s}: asleep - awake {', '.join(f'{d:+.1f}' for d in diff)} "
              f"(mean |d| {np.mean(np.abs(diff)):.1f}); seed-to-seed s.d. awake {scatter:.1f}")
    speed = [p["awake"]["wall_s"] / p["asleep"]["wall_s"] for p in rows]
    print(f"  wall time awake / asleep: {', '.join(f'{s:.2f}' for s in speed)} "
          f"(median {statistics.median(speed):.2f})")


def pile(args):
    scene = lattice_pile(3, args.pile_balls)
    model = LinearModel(emod=1e6, kratio=1.0, fric=0.35, dp_nratio=0.3, rr_fric=0.3)
    out = {}
    for label, rule in (("awake", None), ("asleep", _rule(args))):
        sim = Simulation(scene, model, threads=1, deactivation=rule)
        sim.run(time=args.pile_settle)
        t = time.perf_counter()
        sim.run(time=args.pile_time)
        out[label] = time.perf_counter() - t
        asleep = 0.0 if sim.sleep is None else float(sim.sleep.asleep.mean())
        print(f"pile {label:6s}: {args.pile_time} s after {args.pile_settle} s in "
              f"{out[label]:.1f} s wall, {asleep:.0%} asleep, top "
              f"{1e3 * sim.balls.pos[:, -1].max():.2f} mm", flush=True)
    print(f"  static pile of {args.pile_balls} spheres: awake / asleep "
          f"{out['awake'] / out['asleep']:.2f}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", type=int, default=1)
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--scale", type=float, default=2.0)
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--speed", type=float, default=None,
                   help="rest speed [m/s] (default: Deactivation's, 1 %% of sqrt(g R))")
    p.add_argument("--after", type=float, default=Deactivation.after, help="[s]")
    p.add_argument("--pile-balls", type=int, default=4000)
    p.add_argument("--pile-settle", type=float, default=0.6, help="[s]")
    p.add_argument("--pile-time", type=float, default=0.2, help="[s]")
    p.add_argument("--no-pile", action="store_true")
    args = p.parse_args()
    print(f"deactivation: {_rule(args)}")
    deposits(args)
    if not args.no_pile:
        pile(args)


if __name__ == "__main__":
    main()
