"""The ``granular`` command: ``granular demo`` (main job for now) and ``granular bench``."""
import argparse
import sys


def _demo(args):
    from .demo import format_ledger, pour_demo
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


def _bench(args):
    from .bench import main as bench_main
    return bench_main(args)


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
    b = sub.add_parser("bench", help="particle-steps per second, compile times, memory")
    b.add_argument("--n", type=int, default=10000, help="balls per pile")
    b.add_argument("--steps", type=int, default=300, help="steps per timed run")
    b.add_argument("--repeats", type=int, default=3)
    b.add_argument("--dims", default="2,3")
    b.add_argument("--threads", default="1,2")
    b.add_argument("--skip-compile", action="store_true", help="skip the cold-compile timing")
    b.add_argument("--skip-features", action="store_true", help="skip the specialisation table")
    b.set_defaults(func=_bench)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
