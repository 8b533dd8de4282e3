"""Where a cycle's time goes, and what each contact sub-model costs (not CI).

    python benchmarks/kernel_profile.py                 # the seed's 3D case-1 column, 1 thread
    python benchmarks/kernel_profile.py --scale 2       # the same with radii x2 (quicker)

The column of ``granular bench --vs-liggghts``: baffle 1 withdrawn, ``--warm`` cycles run so
that the column is moving. Then

* the stage profile: ``--steps`` cycles with every stage of Fig. 1 timed (ns per ball and
  step), ``--repeats`` times;
* the contact kernel alone, called ``--calls`` times in a row on that state, for the
  collapse model and for variants with sub-models switched off (each variant compiles its
  own kernel, as a Simulation of that model would); medians of ``--repeats``, ratios to
  the full model measured in the same run.

Figures depend on the machine; run it on a quiet one and quote the medians.
"""
import argparse
import collections
import os
import statistics
import sys
import time
import warnings

import numba

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
from granular import LinearModel, Simulation  # noqa: E402
from granular.contact.forces import ball_ball_kernel  # noqa: E402
from granular.scenes.collapse import CALIBRATED, column_scene, default_model  # noqa: E402

#: The stages of ``Simulation.cycle`` (Fig. 1) and, inside them, the kernels and the rebuild.
STAGES = ("half_kick_and_drift", "advance_time", "update_neighbours", "contact_forces",
          "complete_velocities", "check_overlap")
KERNELS = ("forces.ball_ball", "forces.ball_facet", "motion.gather", "motion.kick",
           "motion.kick_and_drift", "rebuild_neighbours")


def column(case, scale, seed, warm):
    scene, _ = column_scene(case, 3, scale, seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")              # the settled column's own overlaps
        sim = Simulation(scene, default_model(**CALIBRATED), max_initial_overlap=0.5,
                         threads=1)
    sim.remove_wall(1)
    sim.run(steps=warm)
    return sim


def stage_profile(sim, steps):
    """ns per ball-step of each stage and kernel over ``steps`` cycles."""
    spent = collections.Counter()

    def timed(name, fn):
        def wrapper(*a, **k):
            t = time.perf_counter()
            out = fn(*a, **k)
            spent[name] += time.perf_counter() - t
            return out
        return wrapper

    def owner(name):
        *path, attr = name.split(".")
        obj = sim
        for part in path:
            obj = getattr(obj, part)
        return obj, attr

    saved = {name: getattr(*owner(name)) for name in STAGES + KERNELS}
    for name, fn in saved.items():
        setattr(*owner(name), timed(name, fn))
    t = time.perf_counter()
    try:
        for _ in range(steps):
            sim.cycle()
    finally:
        for name, fn in saved.items():
            setattr(*owner(name), fn)
    total = time.perf_counter() - t
    scale = 1e9 / (steps * len(sim.balls))
    return {"cycle": total * scale, **{k: v * scale for k, v in spent.items()}}


def kernel_args(sim, model=None, rotation=True):
    """The Simulation's own ball-ball kernel arguments ``(balls, pairs, law, dt)`` for a
    variant ``model``, with copies of the arrays the kernel writes (so timing it leaves
    the Simulation as it was); the history keeps the columns the variant's law declares."""
    model = model or sim.model
    pairs = sim.ball_contacts.arrays
    width = sum(w for _, w in model.history_columns(sim.dim))
    pairs = pairs._replace(
        history=pairs.history[:, :width].copy(), force=pairs.force.copy(),
        torque_other=pairs.torque_other.copy() if rotation else pairs.torque_other[:0],
        own_force=pairs.own_force.copy(),
        own_torque=pairs.own_torque.copy() if rotation else pairs.own_torque[:0])
    return sim.balls.arrays(), pairs, model.params(), sim.dt


def variants(model):
    """(label, LinearModel, rotation) of the kernel variants, the collapse model first."""
    e = dict(emod=model.emod, kratio=model.kratio)
    f, dn, rr = model.fric, model.dp_nratio, model.rr_fric
    return [("full: friction, rotation, rolling resistance, dashpot",
             LinearModel(**e, fric=f, dp_nratio=dn, dp_mode=model.dp_mode, rr_fric=rr), True),
            ("no rolling resistance", LinearModel(**e, fric=f, dp_nratio=dn), True),
            ("no dashpot", LinearModel(**e, fric=f, rr_fric=rr), True),
            ("neither", LinearModel(**e, fric=f), True),
            ("frictionless, dashpot", LinearModel(**e, dp_nratio=dn), True),
            ("frictionless, no dashpot", LinearModel(**e), True),
            ("no rotation (friction, dashpot)", LinearModel(**e, fric=f, dp_nratio=dn), False)]


def time_kernel(sim, model, rotation, calls):
    kernel = ball_ball_kernel(3, model.friction, rotation, model.rolling and rotation)
    if not rotation:
        model = model.replace(rr_fric=0.0)
    args = kernel_args(sim, model, rotation)
    history0 = args[1].history.copy()
    kernel(*args)                                    # compile or load
    t = time.perf_counter()
    for _ in range(calls):
        args[1].history[:] = history0                 # the same state every call
        kernel(*args)
    return (time.perf_counter() - t) / calls / len(sim.balls) * 1e9


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", type=int, default=1)
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--warm", type=int, default=50, help="cycles before timing")
    p.add_argument("--steps", type=int, default=300, help="cycles of the stage profile")
    p.add_argument("--calls", type=int, default=20, help="kernel calls per variant run")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    numba.set_num_threads(1)
    sim = column(args.case, args.scale, args.seed, args.warm)
    n = len(sim.balls)
    print(f"kernel_profile: case {args.case} column, {n} spheres (radii x{args.scale:g}, "
          f"seed {args.seed}), {len(sim.contacts.ball_ball) / n:.2f} candidate pairs per ball, "
          f"1 thread, dt {sim.dt:.3g} s")
    runs = [stage_profile(sim, args.steps) for _ in range(args.repeats)]
    print(f"\nstage profile, ns per ball-step ({args.repeats} runs of {args.steps} cycles):")
    for key in ["cycle", *STAGES, *KERNELS]:
        values = [r.get(key, 0.0) for r in runs]
        label = key.strip("_").replace("_", " ")
        print(f"  {label:18s} {statistics.median(values):7.1f}   "
              f"(runs {', '.join(f'{v:.1f}' for v in values)})")
    table = variants(sim.model)
    times = {label: [] for label, *_ in table}
    for _ in range(args.repeats):
        for label, model, rotation in table:          # alternated, as the rules ask
            times[label].append(time_kernel(sim, model, rotation, args.calls))
    full = statistics.median(times[table[0][0]])
    print(f"\ncontact kernel alone, ns per ball-step (medians of {args.repeats} runs of "
          f"{args.calls} calls):")
    for label, *_ in table:
        med = statistics.median(times[label])
        print(f"  {label:55s} {med:7.1f}  x{med / full:.2f}")


if __name__ == "__main__":
    main()
