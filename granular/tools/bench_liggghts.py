"""``granular bench --vs-liggghts``: the same settled 3D column in granular and in LIGGGHTS.

Both engines start from the seed's settled case-1 column (about 25,500 spheres) with baffle
1 withdrawn, run the same number of steps at the same timestep, skin and linear model, at
1 and 2 cores (numba threads; LIGGGHTS MPI ranks via ``mpirun -np``, split along y so that
each rank holds half the column). Runs alternate between the engines and the core counts,
so that the ratio is measured under the same machine load; figures are medians.
LIGGGHTS's own "Loop time" is used (it excludes reading the deck), and ours times the
cycles only (the kernels are compiled and the Simulation built before the clock starts).

``--full`` also runs the whole collapse in both and measures both deposits with
:mod:`granular.measure`, reading LIGGGHTS's final dump back. :func:`run_vs_liggghts` is
the command as a function.
"""
import os
import shutil
import statistics
import subprocess
import tempfile
import time
import warnings

import numpy as np

from . import liggghts
from ..cycle import Simulation
from ..scenes.collapse import CALIBRATED, default_model, measure_deposit


def find_liggghts():
    """The LIGGGHTS executable (``$GRANULAR_LIGGGHTS``, ``liggghts`` or ``lmp_auto`` on the
    PATH), or None."""
    for name in (os.environ.get("GRANULAR_LIGGGHTS"), "liggghts", "lmp_auto"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _mpi_command(exe, ranks):
    if ranks == 1:
        return [exe]
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise RuntimeError("mpirun not found: install an MPI (Debian: openmpi-bin) to run "
                           "LIGGGHTS on several ranks.")
    extra = ["--allow-run-as-root", "--oversubscribe"] if "Open MPI" in subprocess.run(
        [mpirun, "--version"], capture_output=True, text=True).stdout else []
    return [mpirun, *extra, "-np", str(ranks), exe]


def run_liggghts(exe, deck, ranks, timeout=3600):
    """Run a deck; returns (loop seconds summed over its runs, the log text)."""
    folder = os.path.dirname(deck)
    log = os.path.join(folder, f"log.{ranks}")
    # (not "-screen none": LIGGGHTS 3.8 crashes reading an STL mesh without a screen)
    cmd = _mpi_command(exe, ranks) + ["-in", os.path.basename(deck), "-echo", "none",
                                      "-log", os.path.basename(log)]
    # errors="replace": a crashing LIGGGHTS may print bytes that are not text
    proc = subprocess.run(cmd, cwd=folder, capture_output=True, text=True, errors="replace",
                          timeout=timeout)
    text = open(log, errors="replace").read() if os.path.exists(log) else ""
    loops = liggghts.loop_time(text)
    if proc.returncode != 0 or not loops:
        tail = (text or proc.stdout + proc.stderr)[-2000:]
        raise RuntimeError(f"LIGGGHTS failed (exit {proc.returncode}) on {deck}:\n{tail}")
    return sum(t for t, *_ in loops), text


def _our_simulation(scene, model, threads):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")              # the settled column's own overlaps
        sim = Simulation(scene, model, max_initial_overlap=0.5, threads=threads)
    sim.remove_wall(1)                               # instant withdrawal, as in the deck
    return sim


def our_rate(scene, model, steps, threads):
    """Particle-steps per second of ``steps`` cycles from the column (fresh state)."""
    sim = _our_simulation(scene, model, threads)
    t = time.perf_counter()
    sim.run(steps=steps)
    return len(sim.balls) * steps / (time.perf_counter() - t), sim


#: What ``granular bench --vs-liggghts`` says when there is no LIGGGHTS to run.
NOT_FOUND = ("LIGGGHTS not found. Install it (Debian: apt-get install liggghts openmpi-bin) "
             "or set GRANULAR_LIGGGHTS to its executable.")


def run_vs_liggghts(case=1, scale=1.0, seed=0, steps=300, repeats=3, cores=(1, 2),
                    full=False, seeds=(0, 1), exe=None, echo=None):
    """The same settled 3D column in granular and in LIGGGHTS (``granular bench
    --vs-liggghts``): particle-steps per second at each core count.

    Parameters
    ----------
    case : int
        The column, 1-6.
    scale : float
        Factor on every ball radius.
    seed : int
        Seed of the column's packing.
    steps : int
        Steps per timed run, after baffle 1 is withdrawn.
    repeats : int
        Timed runs per engine and core count (their median is reported).
    cores : sequence of int
        numba threads for granular, MPI ranks for LIGGGHTS.
    full : bool
        Also run the whole collapse to rest in both engines at each core count and compare
        the wall times and deposits (:func:`full_collapse`), for each seed of ``seeds``.
    exe : str, optional
        The LIGGGHTS executable (default: :func:`find_liggghts`).
    echo : callable, optional
        Given each line of the report as it is measured (e.g. ``print``).

    Returns
    -------
    dict
        ``balls``, ``ours`` and ``theirs`` (cores -> particle-steps/s of each run) and,
        with ``full``, ``deposits`` (as :func:`full_collapse`).

    Raises
    ------
    FileNotFoundError
        No LIGGGHTS executable (:data:`NOT_FOUND`).
    """
    echo = echo or (lambda *_: None)
    exe = exe or find_liggghts()
    if exe is None:
        raise FileNotFoundError(NOT_FOUND)
    cores = list(cores)
    model = default_model(**CALIBRATED)
    work = tempfile.mkdtemp(prefix="granular-vs-liggghts-")
    t = time.perf_counter()
    decks, scene = _column_decks(work, cores, case, scale, seed, model, steps)
    echo(f"granular bench --vs-liggghts: case {case} column, {len(scene.balls)} "
         f"spheres (seed {seed}, radii x{scale:g}), {steps} steps after "
         f"baffle 1 is withdrawn; column ready in {time.perf_counter() - t:.0f} s")
    _warm_up(exe, decks, scene, model, cores, echo)
    ours, theirs = _alternate_runs(exe, decks, scene, model, steps, repeats, cores)
    _echo_rate_table(ours, theirs, cores, echo)
    out = dict(balls=len(scene.balls), ours=ours, theirs=theirs)
    if full:
        out["deposits"] = full_collapse(exe, case, scale, seeds, model, cores, work,
                                        echo=echo)
    shutil.rmtree(work, ignore_errors=True)
    return out


def _column_decks(work, cores, case, scale, seed, model, steps):
    """One deck of the column per core count (its MPI grid split along y), in
    ``work/np<cores>``; returns ``({cores: deck path}, the column's scene)``."""
    decks = {}
    for p in cores:
        decks[p], scene, _ = liggghts.collapse_deck(
            os.path.join(work, f"np{p}"), case=case, scale=scale, seed=seed,
            model=model, steps=steps, processors=f"1 {p} 1")
    return decks, scene


def _warm_up(exe, decks, scene, model, cores, echo):
    """Compile our kernels on the column, then say both engines' settings."""
    sim = _our_simulation(scene, model, max(cores))
    sim.run(steps=3)                                 # compile (or load the cache)
    echo(f"  dt {sim.dt:.3g} s, skin {sim.skin * 1e3:.2f} mm, model {model!r}")
    echo(f"  LIGGGHTS: {exe} ({deck_note(decks[cores[0]])})")


def _alternate_runs(exe, decks, scene, model, steps, repeats, cores):
    """Particle-steps per second of each run, granular and LIGGGHTS in turn at each core
    count; returns ``(ours, theirs)``, each cores -> [runs]."""
    ours = {p: [] for p in cores}
    theirs = {p: [] for p in cores}
    for _ in range(repeats):
        for p in cores:
            ours[p].append(our_rate(scene, model, steps, p)[0])
            seconds, _ = run_liggghts(exe, decks[p], p)
            theirs[p].append(len(scene.balls) * steps / seconds)
    return ours, theirs


def _echo_rate_table(ours, theirs, cores, echo):
    """The medians and the runs of both engines, one row per core count."""
    echo(f"\n  {'cores':>5s}  {'granular p-steps/s':>19s}  {'LIGGGHTS p-steps/s':>19s}  "
         f"{'ratio':>6s}   runs (granular | LIGGGHTS)")
    for p in cores:
        a, b = statistics.median(ours[p]), statistics.median(theirs[p])
        echo(f"  {p:5d}  {a:19.3g}  {b:19.3g}  {a / b:6.2f}   "
             f"{', '.join(f'{x:.3g}' for x in ours[p])} | "
             f"{', '.join(f'{x:.3g}' for x in theirs[p])}")


def deck_note(deck):
    with open(deck) as f:
        return next(line for line in f if line.startswith("pair_style")).strip()


def liggghts_deposit(exe, work, case, scale, seed, sim_time, ranks, model=None):
    """Run a case's collapse in LIGGGHTS for ``sim_time`` [s] on ``ranks`` MPI ranks;
    returns (its deposit measured with granular's tools, balls, LIGGGHTS loop seconds,
    wall seconds)."""
    deck, scene, info = liggghts.collapse_deck(work, case=case, scale=scale, seed=seed,
                                               model=model, time=sim_time,
                                               processors=f"1 {ranks} 1")
    t = time.perf_counter()
    loop, _ = run_liggghts(exe, deck, ranks, timeout=6 * 3600)
    wall = time.perf_counter() - t
    frame = liggghts.read_dump(os.path.join(work, "dump", "granular.final.liggghts"))[-1]
    return measure_deposit(liggghts.scene_from_frame(frame), info), len(frame), loop, wall


def full_collapse(exe, case, scale, seeds, model, cores, work, echo=None):
    """Run the whole collapse of ``case`` to rest in both engines, once per packing seed
    and core count (granular on that many threads, LIGGGHTS on that many ranks, in turn);
    returns ``[(seed, cores, ours, theirs, LIGGGHTS wall seconds, LIGGGHTS balls)]``
    (``ours`` as :func:`granular.scenes.collapse.run_collapse`'s result, ``theirs`` as
    :func:`granular.scenes.collapse.measure_deposit`'s). LIGGGHTS runs for the model time
    granular took to come to rest. ``echo`` is given the report's lines."""
    from ..scenes.collapse import run_collapse
    echo = echo or (lambda *_: None)
    cores = [cores] if isinstance(cores, int) else list(cores)
    echo(f"\n  whole collapse to rest, {', '.join(map(str, cores))} cores "
         "(granular threads, LIGGGHTS ranks), alternated:")
    rows = []
    for seed in seeds:
        for p in cores:
            _, ours = run_collapse(case=case, dim=3, scale=scale, seed=seed, model=model,
                                   threads=p)
            theirs, n, _, wall = liggghts_deposit(exe, os.path.join(work, f"full{seed}-{p}"),
                                                  case, scale, seed, ours["sim_time_s"], p,
                                                  model)
            rows.append((seed, p, ours, theirs, wall, n))
    _echo_deposits(rows, cores, echo)
    return rows


def _echo_deposits(rows, cores, echo):
    """Both engines' deposits and wall times to rest, and the speed ratio per core count."""
    echo(f"  {'seed':>4s} {'cores':>5s} {'engine':>9s} {'balls':>6s} {'H mm':>6s} {'L mm':>6s} "
         f"{'angle':>6s} {'sim s':>6s} {'wall s':>7s}")
    for seed, p, ours, theirs, wall, n in rows:
        echo(f"  {seed:4d} {p:5d} {'granular':>9s} {ours['particles']:6d} "
             f"{ours['height_mm']:6.0f} {ours['length_mm']:6.0f} {ours['angle_deg']:6.1f} "
             f"{ours['sim_time_s']:6.2f} {ours['wall_s']:7.0f}")
        echo(f"  {seed:4d} {p:5d} {'LIGGGHTS':>9s} {n:6d} {theirs['height_mm']:6.0f} "
             f"{theirs['length_mm']:6.0f} {theirs['angle_deg']:6.1f} "
             f"{ours['sim_time_s']:6.2f} {wall:7.0f}")
    for p in cores:
        ratios = [wall / r[2]["wall_s"] for r in rows if r[1] == p for wall in [r[4]]]
        echo(f"  {p} core(s): granular {statistics.median(ratios):.2f} x LIGGGHTS's speed "
             f"to rest (median of {len(ratios)}: {', '.join(f'{x:.2f}' for x in ratios)})")
    seeds = sorted({r[0] for r in rows})
    if len(seeds) > 1:
        first = [r for r in rows if r[1] == rows[0][1]]
        for key in ("height_mm", "length_mm", "angle_deg"):
            o = np.array([r[2][key] for r in first])
            g = np.array([r[3][key] for r in first])
            echo(f"  {key}: granular {o.mean():.1f} ± {o.std():.1f}, LIGGGHTS "
                 f"{g.mean():.1f} ± {g.std():.1f} (mean ± scatter over seeds)")
