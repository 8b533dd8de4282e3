"""``granular bench``: particle-steps per second on settled piles, compile times, memory.

Figures are medians of several timed runs; the thread counts alternate within one
process so that their ratio is measured under the same machine load. Cold compile time
is measured in a fresh process with an empty numba cache, the cached start in a second
fresh process. :func:`run_bench` is ``granular bench``, :func:`scaling` ``granular bench
--scaling``; both return their figures and give their report's lines to ``echo``.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
import warnings

import numba
import numpy as np

from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..scenes.pile import lattice_pile

_STARTUP = r"""
import time
t0 = time.perf_counter()
import numpy as np
import granular as gr
from granular.scenes import lattice_pile
t1 = time.perf_counter()
out = []
for dim in (2, 3):
    t = time.perf_counter()
    sim = gr.Simulation(lattice_pile(dim, 50), gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35))
    sim.run(steps=2)
    out.append(time.perf_counter() - t)
print(t1 - t0, out[0], out[1])
"""


def startup_times():
    """(import, first 2D run, first 3D run) seconds: cold (empty cache) and cached."""
    results = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold", "cached"):
            out = subprocess.run([sys.executable, "-c", _STARTUP], env=env, check=True,
                                 capture_output=True, text=True).stdout.split()
            results[label] = tuple(float(x) for x in out)
    return results


def settled(dim, n, model=None, seed=0):
    """A settled pile of ``n`` balls (Table 1 material), ready to time."""
    model = model or LinearModel(emod=1e6, kratio=1.0, fric=0.35)
    sim = Simulation(lattice_pile(dim, n, seed=seed), model, local_damping=0.7)
    height = sim.balls.pos[:, -1].max()
    sim.run(time=1.5 * np.sqrt(2 * height / 9.81) + 0.15)
    return sim


def rate(sim, steps, threads):
    """Particle-steps per second of ``steps`` cycles at ``threads`` threads."""
    sim.threads = threads
    sim.run(steps=5)
    t = time.perf_counter()
    sim.run(steps=steps)
    return len(sim.balls) * steps / (time.perf_counter() - t)


def clone(sim, model=None, rotation=None, walls=True, gravity=True):
    """A new Simulation starting from ``sim``'s state, with features switched off."""
    from ..scene import Scene
    scene = Scene(dim=sim.dim, gravity=sim.gravity if gravity else np.zeros(sim.dim),
                  rotation=sim.rotation if rotation is None else rotation,
                  domain=sim.domain)
    b = sim.balls
    scene.add_balls(b.pos, b.radius, b.density, vel=b.vel * 0.0)
    if walls:
        for w in sim.walls:
            scene.add_wall(w)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the settled pile's own overlaps
        return Simulation(scene, model or sim.model, dt=sim.dt,
                          local_damping=sim.local_damping, max_initial_overlap=1.0,
                          threads=sim.threads)


def tiled(sim, copies):
    """A new Simulation of ``copies`` side-by-side copies of a settled pile (along x, and
    y in 3D) in one box: the same packing at ``copies**(dim - 1)`` times the size."""
    from .. import walls
    from ..scene import Scene
    b = sim.balls
    box = sim.walls[0].facets.reshape(-1, sim.dim)
    size = box.max(axis=0)
    offsets = np.stack(np.meshgrid(*([np.arange(copies)] * (sim.dim - 1)), indexing="ij"),
                       -1).reshape(-1, sim.dim - 1) * size[:-1]
    scene = Scene(dim=sim.dim)
    for off in offsets:
        shift = np.append(off, 0.0)
        scene.add_balls(b.pos + shift, b.radius, b.density)
    hi = size.copy()
    hi[:-1] *= copies
    scene.add_wall(walls.box(np.zeros(sim.dim), hi))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the settled pile's own overlaps
        return Simulation(scene, sim.model, dt=sim.dt, max_initial_overlap=1.0)


#: Copies per axis for the scaling curve: 1e3 to 1e5 balls from a 1,000-ball pile.
SCALING_COPIES = {2: (1, 3, 10, 30, 100), 3: (1, 2, 3, 5, 10)}


def _silent(*_args, **_kw):
    pass


def scaling(dims=(2, 3), steps=300, repeats=3, threads=1, echo=None):
    """Nanoseconds per particle-step from 1e3 to 1e5 balls (tiled settled piles)
    (``granular bench --scaling``).

    Returns ``{dim: [(balls, median ns, [ns of each run]), ...]}``; ``echo`` (e.g.
    ``print``) is given each line of the report as it is measured.
    """
    echo = echo or _silent
    out = {}
    for dim in dims:
        base = settled(dim, 1000)
        echo(f"\n{dim}D cost per particle-step against size ({threads} thread(s), tiles of "
             f"a settled 1,000-ball pile, {steps} steps, median of {repeats}):")
        rows = []
        for c in SCALING_COPIES[dim]:
            sim = tiled(base, c)
            ns = [1e9 / rate(sim, steps, threads) for _ in range(repeats)]
            rows.append((len(sim.balls), statistics.median(ns), ns))
        mid = statistics.median([r[1] for r in rows])
        for n, med, ns in rows:
            echo(f"  {n:7d} balls: {med:6.1f} ns/particle-step (x{med / mid:.2f} of the "
                 f"median; runs {', '.join(f'{x:.0f}' for x in ns)})")
        out[dim] = rows
    return out


def run_bench(n=10000, steps=300, repeats=3, dims=(2, 3), threads=(1, 2),
              compile_times=True, features=True, echo=None):
    """Particle-steps per second on settled piles, start times, memory and the gain of
    switching features off (``granular bench``).

    Parameters
    ----------
    n : int
        Balls per pile.
    steps : int
        Steps per timed run.
    repeats : int
        Timed runs per figure (their median is reported).
    dims : sequence of {2, 3}
    threads : sequence of int
        Thread counts, alternated within each repeat (those above numba's count are
        dropped); the first is the reference of the speed-ups.
    compile_times : bool
        Time the start in fresh processes: cold (empty numba cache) and cached.
    features : bool
        Time the same pile with rotation, friction, gravity or walls switched off.
    echo : callable, optional
        Given each line of the report as it is measured (e.g. ``print``).

    Returns
    -------
    dict
        ``startup`` (as :func:`startup_times`, when timed) and, per dimension, ``balls``,
        ``pairs``, ``rates`` (threads -> particle-steps/s of each run),
        ``bytes_per_ball``, ``peak_bytes_per_ball`` and ``features`` (name -> rates).
    """
    echo = echo or _silent
    threads = [t for t in threads if t <= numba.config.NUMBA_NUM_THREADS]
    echo(f"granular bench: numba {numba.__version__}, numpy {np.__version__}, "
         f"{numba.config.NUMBA_NUM_THREADS} threads available, layer "
         f"{numba.config.THREADING_LAYER}")
    out = {}
    if compile_times:
        out["startup"] = _timed_startup(echo)
    for dim in dims:
        out[dim] = _bench_pile(dim, n, steps, repeats, threads, features, echo)
    return out


def _timed_startup(echo):
    """:func:`startup_times`, with a report line for the cold and the cached start."""
    st = startup_times()
    for label in ("cold", "cached"):
        imp, t2, t3 = st[label]
        echo(f"  start ({label:6s}): import {imp:5.2f} s, first 2D run {t2:6.2f} s, "
             f"first 3D run {t3:6.2f} s")
    return st


def _bench_pile(dim, n, steps, repeats, threads, features, echo):
    """:func:`run_bench`'s figures for one dimension: a settled pile's rates at each
    thread count, its memory, and (with ``features``) the feature table."""
    t = time.perf_counter()
    sim = settled(dim, n)
    settle_s = time.perf_counter() - t
    n_pairs = len(sim.contacts.ball_ball)
    echo(f"\n{dim}D settled pile: {len(sim.balls)} balls, {n_pairs} candidate pairs, "
         f"dt {sim.dt:.3g} s, settled in {settle_s:.1f} s ({sim.steps} steps)")
    rates = _thread_rates(sim, steps, repeats, threads, echo)
    arrays, peak = _memory_per_ball(sim, echo)
    out = dict(balls=len(sim.balls), pairs=n_pairs, rates=rates,
               bytes_per_ball=arrays, peak_bytes_per_ball=peak)
    if features:
        out["features"] = _feature_rates(sim, steps, repeats, max(threads), echo)
    return out


def _thread_rates(sim, steps, repeats, threads, echo):
    """Particle-steps/s of each run at each thread count (alternated within a repeat)."""
    rates = {t: [] for t in threads}
    for _ in range(repeats):
        for th in threads:
            rates[th].append(rate(sim, steps, th))
    base = statistics.median(rates[threads[0]])
    for th in threads:
        med = statistics.median(rates[th])
        echo(f"  threads {th}: median {med:.3g} particle-steps/s "
             f"(runs {', '.join(f'{r:.3g}' for r in rates[th])}); "
             f"x{med / base:.2f} vs {threads[0]} thread(s)")
    return rates


#: The ball arrays counted as a simulation's state by :func:`_memory_per_ball`.
_STATE_ARRAYS = ("pos", "vel", "angular", "radius", "density", "mass", "inertia", "force",
                 "torque_angular")


def _memory_per_ball(sim, echo):
    """Bytes per ball held in the state and pair arrays, and the peak allocated while the
    neighbours are rebuilt."""
    tracemalloc.start()
    sim.run(steps=20)
    sim.rebuild_neighbours()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    state = sum(getattr(sim.balls, k).nbytes for k in _STATE_ARRAYS)
    arrays = state + sum(a.nbytes for a in sim.ball_contacts.arrays)
    echo(f"  memory: {arrays / len(sim.balls):.0f} bytes/ball in state and pair arrays, "
         f"peak {peak / len(sim.balls):.0f} bytes/ball allocated during a rebuild")
    return arrays / len(sim.balls), peak / len(sim.balls)


def _feature_rates(sim, steps, repeats, th, echo):
    """Rates of the same pile with one feature after another switched off, at ``th``
    threads: name -> particle-steps/s of each run."""
    variants = [
        ("full (friction, rotation, walls)", clone(sim)),
        ("no rotation", clone(sim, rotation=False)),
        ("frictionless (no shear history)",
         clone(sim, model=LinearModel(emod=1e6, kratio=1.0, fric=0.0))),
        ("no gravity, walls kept", clone(sim, gravity=False)),
        ("no gravity, no walls (no facet search)", clone(sim, walls=False, gravity=False)),
    ]
    med = {}
    for _ in range(repeats):
        for name, v in variants:
            med.setdefault(name, []).append(rate(v, steps, th))
    full = statistics.median(med[variants[0][0]])
    echo(f"  only what the scene needs ({th} threads, same pile):")
    for name, _ in variants:
        m = statistics.median(med[name])
        echo(f"    {name:40s} {m:.3g} particle-steps/s  x{m / full:.2f}")
    return med
