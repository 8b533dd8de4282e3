"""``granular calibrate``: sweep contact parameters over cases 1-4 against Table 4's tests.

Like the source study (§III), the mesoscale parameters are tuned so that the deposit's
height, length and inclination match the laboratory tests of the four single-baffle
columns. Each point of the grid runs the four cases, all in parallel on Dask
(:mod:`granular.tools.sweep`: a LocalCluster, a scheduler address, or serially); its error is
the mean relative difference to the test values over the 12 numbers.

:func:`run_calibration` runs the grid; :func:`calibration_summary` is the text the command
prints. Running on Dask needs the ``calibrate`` extra (``pip install
'granular-dem[calibrate]'``); ``scheduler="serial"`` does not.
"""
import itertools
import json

from ..scenes.collapse import TABLE4, default_model, run_collapse
from .sweep import run_sweep


def _one(job):
    case, dim, scale, seed, fric, rr_fric, restitution = job
    model = default_model(rr_fric=rr_fric, restitution=restitution)
    model = model.replace(fric=fric)
    _, r = run_collapse(case=case, dim=dim, scale=scale, seed=seed, model=model)
    return job, (r["height_mm"], r["length_mm"], r["angle_deg"], r["particles"], r["wall_s"])


def point_error(results):
    """Mean relative difference to Table 4's test values over cases and quantities."""
    errs = []
    for case, (h, length, angle, *_rest) in results.items():
        th, tl, ta = TABLE4[case]["test"]
        errs += [abs(h - th) / th, abs(length - tl) / tl, abs(angle - ta) / ta]
    return sum(errs) / len(errs)


def run_calibration(frics=(0.35,), rr_frics=(0.1, 0.2, 0.3, 0.5), restitutions=(0.2, 0.4),
                    dim=2, scale=1.0, seed=0, cases=(1, 2, 3, 4), workers=None,
                    scheduler=None, json_path=None):
    """Run the grid ``frics x rr_frics x restitutions`` over ``cases``; returns the points,
    best first.

    With no arguments this is ``granular calibrate``. Each point is a dict: ``fric``,
    ``rr_fric``, ``restitution``, ``error`` (:func:`point_error`) and ``cases`` (case ->
    ``height_mm``, ``length_mm``, ``angle_deg``, ``particles``, ``wall_s``).

    Parameters
    ----------
    frics, rr_frics, restitutions : sequence of float
        The friction coefficients, rolling resistance coefficients mu_r and normal
        restitutions of the grid [-].
    dim : {2, 3}
        Discs or spheres.
    scale : float
        Factor on every ball radius (> 1: fewer, larger balls).
    seed : int
        Seed of the columns' packings.
    cases : sequence of int
        The columns, among Table 4's 1-4.
    workers : int, optional
        Worker processes of the local Dask cluster (default: one per core).
    scheduler : None, "serial" or str
        None: a Dask LocalCluster of ``workers`` processes; ``"serial"``: here, one job
        after another (no Dask needed); otherwise a Dask scheduler address (see
        :func:`granular.tools.sweep.run_sweep`).
    json_path : str, optional
        Write the points to this file as JSON.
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
    out.sort(key=lambda p: p["error"])
    if json_path:
        with open(json_path, "w") as f:
            json.dump(out, f, indent=2, default=float)
    return out


def _case_list(cases):
    cases = list(cases)
    if len(cases) > 2 and cases == list(range(cases[0], cases[-1] + 1)):
        return f"{cases[0]}-{cases[-1]}"
    return ", ".join(str(c) for c in cases)


def calibration_summary(points, dim=2, scale=1.0):
    """The text ``granular calibrate`` prints for :func:`run_calibration`'s points: the
    grid, best first, and the best point."""
    cases = list(points[0]["cases"])
    lines = [f"granular calibrate: {len(points)} points x cases {_case_list(cases)}, {dim}D, "
             f"scale {scale}; error = mean |ours - test| / test over H, L, angle",
             f"{'fric':>5s} {'rr_fric':>7s} {'e':>5s} {'error':>7s}   " + "   ".join(
                 f"case {c}: H/L/angle" for c in cases)]
    for p in points:
        cells = "   ".join(f"{v['height_mm']:4.0f}/{v['length_mm']:4.0f}/{v['angle_deg']:4.1f}"
                           for v in p["cases"].values())
        lines.append(f"{p['fric']:5.2f} {p['rr_fric']:7.2f} {p['restitution']:5.2f} "
                     f"{p['error']:7.3f}   {cells}")
    best = points[0]
    lines.append(f"best: fric {best['fric']}, rr_fric {best['rr_fric']}, restitution "
                 f"{best['restitution']} (error {best['error']:.3f})")
    return "\n".join(lines)
