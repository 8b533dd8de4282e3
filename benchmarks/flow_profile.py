"""Where a cycle's time goes during the active flow of a collapse (not CI).

    python benchmarks/flow_profile.py                    # the seed's 3D case-1 column
    python benchmarks/flow_profile.py --threads 2 --scale 2

The column of ``granular bench --vs-liggghts`` (baffle 1 withdrawn at once) runs to
``--start`` seconds, into the flow, then ``--steps`` cycles are timed stage by stage
(:func:`kernel_profile.stage_profile`), with the neighbour rebuilds counted: how often
they come and what each costs per ball. The first 1,000 steps after the withdrawal, the
window of the older benchmark, are timed the same way for comparison.
"""
import argparse
import os
import statistics
import sys
import time

import numba

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from kernel_profile import KERNELS, STAGES, column, stage_profile  # noqa: E402


def window(sim, steps, repeats):
    """Median stage profile of ``repeats`` runs of ``steps`` cycles, and the rebuilds."""
    before = sim.rebuilds
    runs = [stage_profile(sim, steps) for _ in range(repeats)]
    built = sim.rebuilds - before
    out = {k: statistics.median(r.get(k, 0.0) for r in runs) for k in runs[0]}
    return out, built, steps * repeats


def show(title, prof, built, steps, n):
    print(f"\n{title}: {built} rebuilds in {steps} steps (one per {steps / max(built, 1):.1f});"
          f" {1e9 / prof['cycle'] / 1e6:.2f} x 10^6 particle-steps/s")
    for key in ["cycle", *STAGES, *KERNELS]:
        if key in prof:
            print(f"  {key.strip('_').replace('_', ' '):22s} {prof[key]:7.1f} ns/ball-step")
    if built:
        per = prof.get("rebuild_neighbours", 0.0) * steps / built
        print(f"  one rebuild: {per:.0f} ns per ball ({per * n / 1e6:.1f} ms)")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", type=int, default=1)
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--start", type=float, default=0.1, help="model time before timing [s]")
    p.add_argument("--steps", type=int, default=500)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    numba.set_num_threads(args.threads)
    t = time.perf_counter()
    sim = column(args.case, args.scale, args.seed, 3)
    sim.threads = args.threads
    n = len(sim.balls)
    print(f"flow_profile: case {args.case}, {n} spheres (radii x{args.scale:g}), "
          f"{args.threads} thread(s), dt {sim.dt:.3g} s, skin {sim.skin * 1e3:.2f} mm; "
          f"ready in {time.perf_counter() - t:.0f} s")
    show("first steps after the withdrawal", *window(sim, args.steps, args.repeats), n)
    sim.run(time=max(args.start - sim.time, 0.0))
    show(f"flow from t = {sim.time:.2f} s", *window(sim, args.steps, args.repeats), n)


if __name__ == "__main__":
    main()
