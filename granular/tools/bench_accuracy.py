"""``granular bench --accuracy``: error against wall time for the timestep, skin and damping.

(a) Analytic impacts, 2D and 3D, at timesteps ``safety`` x the critical estimate: an
elastic head-on pair (contact duration against pi sqrt(m_eff / kn), energy returned), the
same pair with a normal dashpot for e = 0.2 (restitution), and a ball at rest on a floor
(overlap against m g / kn).

(b) The 2D case-1 collapse: the deposit (height, length, angle, and the front of the
profile) at each timestep, skin and restitution, against a converged reference
(``safety`` 0.1). A collapse is chaotic (a change in the last bit of one force changes
which balls roll where), so every point is the mean over three packing seeds and is shown
beside the standard error of that mean: a difference below it is not resolved. Wall
times are of single runs, serially. :func:`run_accuracy` runs both.
"""
import math
import time

import numpy as np

from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..errors import StabilityError
from ..scene import Scene
from ..scenes.collapse import CALIBRATED, TABLE1, default_model, run_collapse
from ..timestep import restitution as restitution_of

SAFETIES = (0.1, 0.2, 0.3, 0.5, 0.7, 1.0)


def _zeta_for(e):
    ln_e = math.log(e)
    return -ln_e / math.sqrt(math.pi**2 + ln_e**2)


def pair_impact(dim, safety, zeta=0.0, r=0.0045, speed=0.5):
    """Two equal balls meeting head-on (no gravity, no friction): returns the contact
    duration, its analytic value, the restitution and the returned energy fraction."""
    model = LinearModel(emod=TABLE1["emod"], kratio=1.0, dp_nratio=zeta)
    scene = Scene(dim=dim, gravity=np.zeros(dim), domain=(np.full(dim, -1.0),
                                                           np.full(dim, 1.0)))
    pos = np.zeros((2, dim))
    pos[1, 0] = 2 * r + 1e-4
    vel = np.zeros((2, dim))
    vel[:, 0] = (0.5 * speed, -0.5 * speed)
    scene.add_balls(pos, r, density=TABLE1["density"], vel=vel)
    sim = Simulation(scene, model, safety=safety)
    m_eff = 0.5 * float(sim.balls.mass[0])
    t_c = math.pi * math.sqrt(m_eff / model.normal_stiffness(r, r, dim=dim))
    gap = []

    def watch(s):
        gap.append((s.time, s.balls.pos[1, 0] - s.balls.pos[0, 0] - 2 * r))
        return len(gap) > 2 and gap[-1][1] > 0 > gap[-2][1]

    ke0 = sim.energy()["kinetic"]
    sim.run(steps=int(50 * t_c / sim.dt) + 100, callback=watch)
    t, g = np.array(gap).T

    def crossing(k):
        return t[k - 1] + (t[k] - t[k - 1]) * g[k - 1] / (g[k - 1] - g[k])

    k_in = int(np.argmax(g < 0))
    k_out = len(g) - 1
    v_out = sim.balls.vel[1, 0] - sim.balls.vel[0, 0]
    return dict(duration=crossing(k_out) - crossing(k_in), t_c=t_c,
                restitution=v_out / speed, energy=sim.energy()["kinetic"] / ke0, dt=sim.dt)


def resting_overlap(dim, safety, r=0.0045):
    """A ball settled on a floor (with a dashpot): overlap and its analytic m g / kn."""
    from ..walls import box
    model = LinearModel(emod=TABLE1["emod"], kratio=1.0, dp_nratio=0.7)
    scene = Scene(dim=dim)
    p = np.full((1, dim), 0.05)
    p[0, -1] = r
    scene.add_balls(p, r, density=TABLE1["density"])
    scene.add_wall(box(np.zeros(dim), np.full(dim, 0.1)))
    sim = Simulation(scene, model, safety=safety)
    sim.run(time=0.2)
    expected = float(sim.balls.mass[0]) * 9.81 / model.normal_stiffness(r, dim=dim)
    return (r - sim.balls.pos[0, -1]) / expected - 1.0


def impacts(dims, safeties=SAFETIES):
    """Rows of the analytic sweep (relative errors) with wall times."""
    rows = []
    e_target = CALIBRATED["restitution"]
    zeta = _zeta_for(e_target)
    for dim in dims:
        for s in safeties:
            t = time.perf_counter()
            try:
                el = pair_impact(dim, s)
                da = pair_impact(dim, s, zeta=zeta)
                rest = resting_overlap(dim, s)
            except StabilityError as err:
                rows.append(dict(dim=dim, safety=s, unstable=str(err)[:60]))
                continue
            rows.append(dict(dim=dim, safety=s, steps_per_contact=el["t_c"] / el["dt"],
                             duration=el["duration"] / el["t_c"] - 1.0,
                             energy=el["energy"] - 1.0,
                             restitution=da["restitution"] / restitution_of(zeta) - 1.0,
                             overlap=rest, wall_s=time.perf_counter() - t))
    return rows


METRICS = ("height", "length", "angle")


def collapse_point(seeds=(0, 1, 2), **kw):
    """The 2D case-1 collapse at one setting, for each packing seed: the mean deposit,
    its seed scatter, the seed-0 profile and the mean wall time of a run."""
    runs = []
    for seed in seeds:
        _, r = run_collapse(case=1, dim=2, seed=seed, **kw)
        runs.append(r)
    out = {k: float(np.mean([r[m] for r in runs])) for k, m in zip(
        METRICS, ("height_mm", "length_mm", "angle_deg"))}
    out["scatter"] = {k: float(np.std([r[m] for r in runs]) / math.sqrt(len(runs)))
                      for k, m in zip(METRICS, ("height_mm", "length_mm", "angle_deg"))}
    out.update(wall_s=float(np.mean([r["wall_s"] for r in runs])),
               steps=int(np.mean([r["steps"] for r in runs])),
               profile=(runs[0]["profile_x"], runs[0]["profile_h"]),
               residual=float(np.max(np.abs([r["energy_residual"] for r in runs]))),
               dt=runs[0]["dt_s"])
    return out


def deposit_error(point, ref):
    """Mean relative difference of the seed-mean height, length and angle to the
    reference's."""
    return float(np.mean([abs(point[k] - ref[k]) / ref[k] for k in METRICS]))


def noise_floor(point, ref):
    """The same measure for the standard errors of the two seed means: differences
    below it are not resolved."""
    return float(np.mean([math.hypot(point["scatter"][k], ref["scatter"][k]) / ref[k]
                          for k in METRICS]))


def collapse_sweeps(safeties=(0.25, 0.5, 0.75, 1.0), skins=(0.05, 0.1, 0.2, 0.4),
                    restitutions=(0.1, 0.2, 0.4, 0.6)):
    """The 2D case-1 collapse (:func:`collapse_point`) at a converged reference (safety
    0.1) and along three sweeps: timestep ``safeties``, Verlet ``skins`` [x R_min] and
    normal ``restitutions``. Returns ``dict(reference=point, dt=[(safety, point)], skin=
    [...], damping=[...])``; a point that went unstable is ``dict(unstable=message)``."""
    out = dict(reference=collapse_point(safety=0.1), dt=[], skin=[], damping=[])
    for s in safeties:
        try:
            out["dt"].append((s, collapse_point(safety=s)))
        except StabilityError as err:
            out["dt"].append((s, dict(unstable=str(err)[:60])))
    r_min = TABLE1["r_min"]
    for k in skins:
        out["skin"].append((k, collapse_point(skin=k * r_min)))
    for e in restitutions:
        out["damping"].append((e, collapse_point(model=default_model(
            rr_fric=CALIBRATED["rr_fric"], restitution=e))))
    return out


def run_accuracy(dims=(2, 3), echo=None):
    """Both sweeps of ``granular bench --accuracy``: (a) :func:`impacts` in ``dims``, (b)
    :func:`collapse_sweeps` of the 2D case-1 collapse.

    Returns ``dict(impacts=rows, collapse=sweeps)``; ``echo`` (e.g. ``print``) is given
    each line of the report as it is measured. The figure of the fronts is
    :func:`granular.viz.figures.fronts_figure` of ``sweeps``.
    """
    echo = echo or (lambda *_: None)
    echo("granular bench --accuracy\n\n(a) analytic impacts: relative errors at dt = safety x "
         "critical estimate (restitution target e = 0.2)")
    echo(f"  {'dim':>3s} {'safety':>6s} {'steps/t_c':>9s} {'duration':>9s} {'energy':>9s} "
         f"{'restit.':>9s} {'overlap':>9s} {'wall s':>7s}")
    rows = impacts(dims)
    for r in rows:
        if "unstable" in r:
            echo(f"  {r['dim']:3d} {r['safety']:6.2f}  unstable: {r['unstable']}")
            continue
        echo(f"  {r['dim']:3d} {r['safety']:6.2f} {r['steps_per_contact']:9.1f} "
             f"{r['duration']:+9.2e} {r['energy']:+9.2e} {r['restitution']:+9.2e} "
             f"{r['overlap']:+9.2e} {r['wall_s']:7.2f}")
    out = collapse_sweeps()
    ref = out["reference"]
    echo(f"\n(b) 2D case-1 collapse, means over packing seeds 0-2; error = mean |d| / ref "
         f"over H, L, angle; noise = the same for the seed means' standard errors.\n"
         f"  reference (safety 0.1): {ref['height']:.1f} mm / {ref['length']:.1f} mm / "
         f"{ref['angle']:.1f} deg, {ref['wall_s']:.1f} s a run")
    for label, key in (("safety", "dt"), ("skin / R_min", "skin"),
                       ("restitution", "damping")):
        echo(f"  {label:>12s}  {'H mm':>6s} {'L mm':>6s} {'angle':>6s} {'error':>6s} "
             f"{'noise':>6s} {'steps':>6s} {'wall s':>6s} {'residual':>8s}")
        for v, p in out[key]:
            if "unstable" in p:
                echo(f"  {v:>12g}  unstable: {p['unstable']}")
                continue
            echo(f"  {v:>12g}  {p['height']:6.1f} {p['length']:6.1f} {p['angle']:6.1f} "
                 f"{deposit_error(p, ref):6.3f} {noise_floor(p, ref):6.3f} {p['steps']:6d} "
                 f"{p['wall_s']:6.1f} {p['residual']:8.1e}")
    return dict(impacts=rows, collapse=out)
