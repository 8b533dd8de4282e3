"""``granular calibrate``: sweep contact parameters over cases 1-4 against Table 4's tests.

Like the source study (§III), the mesoscale parameters are tuned so that the deposit's
height, length and inclination match the laboratory tests of the four single-baffle
columns. Each point of the grid runs the four cases, all in parallel on Dask
(:mod:`granular.tools.sweep`: a LocalCluster, a scheduler address, or serially); its error is
the mean relative difference to the test values over the 12 numbers.
"""
import itertools
import json

from ..scenes.collapse import TABLE4, default_model, run_collapse
from .sweep import run_sweep


def _one(job):
    case, dim, scale, seed, fric, rr_fric, restitution = job
    model = default_model(rr_fric=rr_fric, restitution=restitution)
    model.fric = fric
    _, r = run_collapse(case=case, dim=dim, scale=scale, seed=seed, model=model)
    return job, (r["height_mm"], r["length_mm"], r["angle_deg"], r["particles"], r["wall_s"])


def point_error(results):
    """Mean relative difference to Table 4's test values over cases and quantities."""
    errs = []
    for case, (h, length, angle, *_rest) in results.items():
        th, tl, ta = TABLE4[case]["test"]
        errs += [abs(h - th) / th, abs(length - tl) / tl, abs(angle - ta) / ta]
    return sum(errs) / len(errs)


def sweep(frics, rr_frics, restitutions, dim=2, scale=1.0, seed=0, cases=(1, 2, 3, 4),
          workers=None, scheduler=None):
    """Run the grid; returns a list of dicts (parameters, per-case results, error).

    ``scheduler``: None (a Dask LocalCluster of ``workers`` processes), ``"serial"``, or
    a Dask scheduler address (see :func:`granular.tools.sweep.run_sweep`).
    """
    points = list(itertools.product(frics, rr_frics, restitutions))
    jobs = [(c, dim, scale, seed, f, r, e) for (f, r, e) in points for c in cases]
    done = dict(run_sweep(_one, jobs, scheduler=scheduler, workers=workers))
    out = []
    for f, r, e in points:
        per_case = {c: done[(c, dim, scale, seed, f, r, e)] for c in cases}
        out.append(dict(fric=f, rr_fric=r, restitution=e, error=point_error(per_case),
                        cases={c: dict(height_mm=v[0], length_mm=v[1], angle_deg=v[2],
                                       particles=v[3], wall_s=v[4])
                               for c, v in per_case.items()}))
    return sorted(out, key=lambda p: p["error"])


def _floats(text):
    return [float(x) for x in str(text).split(",")]


def main(args):
    points = sweep(_floats(args.fric), _floats(args.rr_fric), _floats(args.restitution),
                   dim=args.dim, scale=args.scale, seed=args.seed, workers=args.workers,
                   scheduler=args.scheduler)
    print(f"granular calibrate: {len(points)} points x cases 1-4, {args.dim}D, scale "
          f"{args.scale}; error = mean |ours - test| / test over H, L, angle")
    print(f"{'fric':>5s} {'rr_fric':>7s} {'e':>5s} {'error':>7s}   " + "   ".join(
        f"case {c}: H/L/angle" for c in (1, 2, 3, 4)))
    for p in points:
        cells = "   ".join(f"{v['height_mm']:4.0f}/{v['length_mm']:4.0f}/{v['angle_deg']:4.1f}"
                           for v in p["cases"].values())
        print(f"{p['fric']:5.2f} {p['rr_fric']:7.2f} {p['restitution']:5.2f} "
              f"{p['error']:7.3f}   {cells}")
    best = points[0]
    print(f"best: fric {best['fric']}, rr_fric {best['rr_fric']}, restitution "
          f"{best['restitution']} (error {best['error']:.3f})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(points, f, indent=2, default=float)
    return 0
