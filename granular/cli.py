"""The ``granular`` command: ``collapse`` (the main job), ``demo``, ``calibrate``, ``bench``,
``export``."""
import argparse
import sys


def _demo(args):
    from .tools.demo import format_ledger, pour_demo
    sim, rep = pour_demo(dim=args.dim, n=args.n, seed=args.seed, figure=args.plot,
                         sim_time=args.time, progress=not args.quiet)
    print(f"granular demo: {rep['particles']} {'discs' if args.dim == 2 else 'spheres'} "
          f"poured into a box ({args.dim}D)")
    print(f"  steps {rep['steps']}, dt {rep['dt_s']:.3e} s, simulated {rep['sim_time_s']:.3f} s,"
          f" wall {rep['wall_s']:.1f} s ({rep['particle_steps_per_s']:.3g} particle-steps/s)")
    print("energy ledger:")
    print(format_ledger(rep["energy"]))
    if args.plot:
        print(f"figure saved to {args.plot}")
    return 0


def _collapse(args):
    from .tools.collapse import main as collapse_main
    return collapse_main(args)


def _calibrate(args):
    from .tools.calibrate import main as calibrate_main
    return calibrate_main(args)


def _bench(args):
    if args.vs_liggghts:
        from .tools.bench_liggghts import main as vs_main
        return vs_main(args)
    if args.accuracy:
        from .tools.bench_accuracy import main as accuracy_main
        return accuracy_main(args)
    from .tools.bench import main as bench_main
    return bench_main(args)


def _export(args):
    from .tools.liggghts import collapse_deck
    deck, scene, info = collapse_deck(args.liggghts, case=args.case, scale=args.scale,
                                      seed=args.seed, steps=args.steps, time=args.time,
                                      dump_every=args.dump_every,
                                      baffle_speed=args.baffle_speed)
    print(f"granular export: case {args.case}, {len(scene.balls)} spheres, "
          f"{len(scene.walls)} walls -> {deck}")
    print(f"  run it: cd {args.liggghts} && liggghts -in {deck.rsplit('/', 1)[-1]}   "
          "(or mpirun -np P liggghts -in ...)")
    print("  read it back: granular.tools.liggghts.read_dump(...) and scene_from_frame(...)")
    return 0


def _ints(text):
    return [int(x) for x in str(text).split(",")]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="granular", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="pour balls into a box, print the energy ledger, save a figure")
    d.add_argument("--dim", type=int, choices=(2, 3), default=2)
    d.add_argument("--n", type=int, default=800, help="number of balls")
    d.add_argument("--time", type=float, default=1.0, help="simulated time [s]")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--plot", default="demo.png", help="figure file ('' for none)")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=_demo)
    from .tools.collapse import DEFAULT_RESTITUTION, DEFAULT_RR_FRIC
    c = sub.add_parser("collapse", help="the paper's column collapse (Tables 2-5), measured "
                       "and compared with PFC and the experiment")
    c.add_argument("--case", type=int, default=1, choices=range(1, 7))
    c.add_argument("--dim", type=int, default=2, choices=(2, 3))
    c.add_argument("--scale", type=float, default=1.0,
                   help="multiply ball radii (>1: fewer, larger balls)")
    c.add_argument("--length-mm", type=float, default=None, help="custom column length L")
    c.add_argument("--height-mm", type=float, default=None, help="custom column height H")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--rr-fric", type=float, default=DEFAULT_RR_FRIC,
                   help="rolling resistance mu_r (PFC rrlinear)")
    c.add_argument("--restitution", type=float, default=DEFAULT_RESTITUTION,
                   help="normal restitution, sets the normal dashpot")
    c.add_argument("--fric", type=float, default=None, help="friction (Table 1: 0.35)")
    c.add_argument("--local-damping", type=float, default=0.0)
    c.add_argument("--baffle-speed", type=float, default=None,
                   help="lift baffle 1 at this speed [m/s] (default: instant removal)")
    c.add_argument("--max-time", type=float, default=None, help="time cap [s]")
    c.add_argument("--threads", type=int, default=None,
                   help="threads for the kernels (default: 1 below 4000 balls, else all)")
    c.add_argument("--json", default=None, help="write the results as JSON")
    c.add_argument("--plot", default="collapse.png", help="figure file ('' for none)")
    c.add_argument("--quiet", action="store_true")
    c.set_defaults(func=_collapse)
    k = sub.add_parser("calibrate", help="sweep friction, rolling resistance and damping over "
                       "cases 1-4 against the laboratory tests (Table 4)")
    k.add_argument("--dim", type=int, default=2, choices=(2, 3))
    k.add_argument("--scale", type=float, default=1.0)
    k.add_argument("--seed", type=int, default=0)
    k.add_argument("--fric", default="0.35", help="comma-separated values")
    k.add_argument("--rr-fric", default="0.1,0.2,0.3,0.5")
    k.add_argument("--restitution", default="0.2,0.4")
    k.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local Dask cluster (default: one per core)")
    k.add_argument("--scheduler", default=None,
                   help="a Dask scheduler address (tcp://host:8786) to run on a cluster, or "
                   "'serial' to run here one job after another")
    k.add_argument("--json", default=None)
    k.set_defaults(func=_calibrate)
    b = sub.add_parser("bench", help="particle-steps per second, compile times, memory")
    b.add_argument("--n", type=int, default=10000, help="balls per pile")
    b.add_argument("--steps", type=int, default=300, help="steps per timed run")
    b.add_argument("--repeats", type=int, default=3)
    b.add_argument("--dims", default="2,3")
    b.add_argument("--threads", default="1,2")
    b.add_argument("--skip-compile", action="store_true", help="skip the cold-compile timing")
    b.add_argument("--skip-features", action="store_true", help="skip the specialisation table")
    b.add_argument("--vs-liggghts", action="store_true",
                   help="the settled 3D case-1 column in granular and LIGGGHTS, same steps")
    b.add_argument("--scaling", action="store_true",
                   help="cost per particle-step from 1e3 to 1e5 balls (first --threads value)")
    b.add_argument("--accuracy", action="store_true",
                   help="speed against error: timestep, skin and damping sweeps")
    b.add_argument("--case", type=int, default=1, choices=range(1, 7),
                   help="--vs-liggghts: the column")
    b.add_argument("--scale", type=float, default=1.0, help="--vs-liggghts: radii factor")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--full", action="store_true",
                   help="--vs-liggghts: also run the whole collapse in both and compare")
    b.add_argument("--seeds", type=_ints, default=[0, 1],
                   help="--vs-liggghts --full: packing seeds (their scatter)")
    b.add_argument("--plot", default="accuracy_fronts.png",
                   help="--accuracy: figure of the deposit fronts ('' for none)")
    b.set_defaults(func=_bench)
    x = sub.add_parser("export", help="write a case's 3D scene as a LIGGGHTS 3.8 deck")
    x.add_argument("--liggghts", required=True, metavar="DIR", help="folder for the deck")
    x.add_argument("--case", type=int, default=1, choices=range(1, 7))
    x.add_argument("--scale", type=float, default=1.0)
    x.add_argument("--seed", type=int, default=0)
    x.add_argument("--steps", type=int, default=None, help="steps to run (default: the "
                   "collapse's time cap)")
    x.add_argument("--time", type=float, default=None, help="simulated time [s]")
    x.add_argument("--dump-every", type=int, default=None, help="steps between dumps")
    x.add_argument("--baffle-speed", type=float, default=None,
                   help="lift baffle 1 at this speed [m/s] (default: instant withdrawal)")
    x.set_defaults(func=_export)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
