"""ParaView output: the balls and the walls of a simulation as VTK files, one instant or a
time series, through meshio (the extra ``vtk``: ``pip install 'granular-dem[vtk]'``).

Files (XML VTK unstructured grids, binary, float64, so values read back exactly):

* ``NAME_balls.vtu``: one point per ball at its centre, a VTK vertex cell each, with the
  point data ``radius`` [m], ``velocity`` [m/s], ``spin`` (angular velocity [rad/s]),
  ``displacement`` [m] (from a reference position, see :func:`ball_fields`), ``id`` (the
  ball's index at the start of the run, kept when other balls leave the domain) and
  ``body`` (its clump's index, -1 for a free ball). Vectors have three components: z = 0
  in 2D, and the 2D spin (about z) is the z component.
* ``NAME_walls.vtu``: the facets still in the scene, where they are now, as a polygon
  mesh: segments (``line`` cells) in 2D, triangles in 3D, each facet with its own points
  (facet k's corners are points ``dim*k ... dim*k + dim - 1``); cell data ``wall`` (the
  wall's index in the scene).

Two files rather than one multiblock, so that ParaView's Glyph filter (spheres scaled by
``radius``) applies to the balls only. :class:`VtkSeries` writes numbered pairs and one
``.pvd`` collection for each, which ParaView opens as a series in time.

>>> import granular as gr
>>> scene = gr.Scene(dim=2)
>>> _ = scene.add_balls([[0.5, 0.05]], radius=0.01, density=1600.0)
>>> sim = gr.Simulation(scene, gr.LinearModel(emod=1e6, kratio=1.0, fric=0.35))
>>> ball_fields(sim)["velocity"].shape
(1, 3)
"""
import os
import pathlib
from collections import namedtuple

import numpy as np

from ._optional import require_extra
from .cycle import Simulation
from .errors import InputError, checked_number
from .scene import Balls

__all__ = ["write_vtk", "VtkSeries", "VtkFiles", "ball_fields", "ball_ids", "wall_mesh",
           "write_pvd"]

#: The files :func:`write_vtk` wrote: ``balls`` and ``walls`` (pathlib.Path).
VtkFiles = namedtuple("VtkFiles", "balls walls")

_NEEDED_BY = "ParaView output (granular.io)"


def _xyz(a, last=False):
    """(n, k) -> (n, 3), zeros in the missing columns (first columns, or the last ones)."""
    a = np.asarray(a, dtype=float)
    a = a[:, None] if a.ndim == 1 else a
    out = np.zeros((a.shape[0], 3))
    if last:
        out[:, 3 - a.shape[1]:] = a
    else:
        out[:, :a.shape[1]] = a
    return out


def _check_sim(sim, owner):
    if not isinstance(sim, Simulation):
        raise InputError(f"{owner}: sim={type(sim).__name__} is not a granular.Simulation; "
                         "pass the simulation whose state to write.")


def ball_ids(sim):
    """Each ball's index at the start of the run, (n,) int: ``arange(n)`` until balls
    leave the domain (``on_exit='remove'``), then the balls left keep their first index
    (read from ``sim.removed``, whose indices are in the numbering before each removal)."""
    ids = np.arange(len(sim.balls) + sum(len(out) for _, out in sim.removed))
    for _, out in sim.removed:
        ids = np.delete(ids, out)
    return ids


def _reference(reference, ids, dim):
    """``reference`` (positions at the start, one row per ball of the start) checked."""
    if reference is None:
        return None
    try:
        ref = np.asarray(reference, dtype=float)
    except (TypeError, ValueError):
        raise InputError("reference: not an array of positions [m]; pass the balls' "
                         "positions at the start, e.g. scene.balls.pos.") from None
    n0 = int(ids.max()) + 1 if ids.size else 0
    if ref.ndim != 2 or ref.shape[1] != dim or ref.shape[0] < n0:
        raise InputError(f"reference: shape {ref.shape} must be (n, {dim}) with a row for "
                         f"each ball at the start ({n0} or more), e.g. scene.balls.pos.")
    return ref


def ball_fields(sim, reference=None):
    """The point data of the balls file, as a dict of arrays (vectors (n, 3), z = 0 in 2D),
    for a :class:`~granular.cycle.Simulation` or plain :class:`~granular.scene.Balls`
    (ids ``arange(n)``, no clumps).

    ``displacement`` is ``pos - reference[id]``: ``reference`` holds the positions at the
    start of the run, one row per ball of the start (e.g. the scene's ``balls.pos``, or
    positions copied from ``sim.balls.pos`` before running). A Simulation does not keep
    its start, so without ``reference`` the displacement is written as zeros.
    """
    b = sim if isinstance(sim, Balls) else sim.balls
    ids = np.arange(len(b)) if isinstance(sim, Balls) else ball_ids(sim)
    ref = _reference(reference, ids, b.dim)
    body = sim.clumps.body.copy() if not isinstance(sim, Balls) and len(sim.clumps) else \
        np.full(len(b), -1, dtype=np.int64)
    disp = np.zeros((len(b), 3)) if ref is None else _xyz(b.pos - ref[ids])
    return {"radius": b.radius.copy(), "velocity": _xyz(b.vel),
            "spin": _xyz(b.angular, last=True), "displacement": disp, "id": ids,
            "body": body}


def wall_mesh(sim):
    """``(points (m, 3), cells (k, dim) int, wall (k,) int)`` of the facets still in the
    scene: facet k's corners are points ``dim*k ...``; a segment (2D) or triangle (3D)."""
    on = sim.walls.facet_on
    facets = sim.walls.facets[on]
    k, dim = facets.shape[0], sim.dim
    return (_xyz(facets.reshape(k * dim, dim)), np.arange(k * dim).reshape(k, dim),
            sim.walls.facet_wall[on].copy())


def _write(meshio, path, points, cell_type, cells, point_data=None, cell_data=None):
    """One .vtu, written beside as ``path.part`` then renamed (never half a file)."""
    mesh = meshio.Mesh(points, [(cell_type, cells)], point_data=point_data or {},
                       cell_data={k: [v] for k, v in (cell_data or {}).items()})
    part = path.with_name(path.name + ".part")
    meshio.write(part, mesh, file_format="vtu")
    os.replace(part, path)


def _write_pair(meshio, sim, stem, reference):
    balls = stem.with_name(stem.name + "_balls.vtu")
    walls = stem.with_name(stem.name + "_walls.vtu")
    n = len(sim.balls)
    _write(meshio, balls, _xyz(sim.balls.pos), "vertex", np.arange(n).reshape(n, 1),
           point_data=ball_fields(sim, reference))
    points, cells, wall = wall_mesh(sim)
    _write(meshio, walls, points, "line" if sim.dim == 2 else "triangle", cells,
           cell_data={"wall": wall})
    return VtkFiles(balls, walls)


def _stem(path):
    """``path`` ('out/deposit' or 'out/deposit.vtu') -> the stem 'out/deposit', checked."""
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise InputError(f"write_vtk: path={path!r} must be a file path, e.g. "
                         "'out/deposit' (writes out/deposit_balls.vtu and _walls.vtu).")
    path = pathlib.Path(path)
    if path.suffix not in ("", ".vtu"):
        raise InputError(f"write_vtk: path={str(path)!r} ends in {path.suffix!r}; give "
                         "'NAME' or 'NAME.vtu' (writes NAME_balls.vtu and NAME_walls.vtu).")
    if not path.parent.is_dir():
        raise InputError(f"write_vtk: the folder {str(path.parent)!r} does not exist; "
                         "create it first or write elsewhere.")
    return path.with_suffix("")


def write_vtk(sim, path, reference=None):
    """Write the balls and the walls of ``sim`` now as ``NAME_balls.vtu`` and
    ``NAME_walls.vtu`` (the module's description says what they hold); returns the
    :data:`VtkFiles` written.

    Parameters
    ----------
    sim : Simulation
    path : str or Path
        ``'DIR/NAME'`` or ``'DIR/NAME.vtu'``; DIR must exist.
    reference : (n0, dim) array [m], optional
        The balls' positions at the start, for ``displacement`` (:func:`ball_fields`);
        without it the displacement is zero.
    """
    _check_sim(sim, "write_vtk")
    stem = _stem(path)
    _reference(reference, ball_ids(sim), sim.dim)
    meshio, = require_extra("vtk", _NEEDED_BY)
    return _write_pair(meshio, sim, stem, reference)


_PVD = """<?xml version="1.0"?>
<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">
  <Collection>
{rows}
  </Collection>
</VTKFile>
"""


def write_pvd(path, frames):
    """The ParaView collection ``path`` of ``frames``, (time [s], file name) pairs, written
    beside and renamed, so that it is whole at every moment."""
    rows = "\n".join(f'    <DataSet timestep="{float(t)!r}" group="" part="0" file="{name}"/>'
                     for t, name in frames)
    part = path.with_name(path.name + ".part")
    part.write_text(_PVD.format(rows=rows), encoding="utf-8")
    os.replace(part, path)


class VtkSeries:
    """Frames of a run for ParaView: ``DIR/NAME_00000_balls.vtu``, ``..._walls.vtu``, ...
    and the collections ``DIR/NAME_balls.pvd`` and ``DIR/NAME_walls.pvd``, which list
    every frame with its simulated time (open them in ParaView: a series in time). Both
    collections are rewritten whole after each frame, so a run that is killed still opens
    with the frames written so far.

    A watcher: ``interval_s`` is the simulated time [s] between frames;
    ``series(sim)`` writes a frame at ``sim.time``; ``series.finish(sim)`` writes the last
    one (unless a frame at ``sim.time`` is already written) and returns the collections.
    From :meth:`Simulation.run <granular.cycle.Simulation.run>`:
    ``sim.run(time=T, callback=series.callback(), every=N)`` writes a frame whenever
    ``interval_s`` has passed since the last one (checked every N cycles).

    Parameters
    ----------
    directory : str or Path
        Made (with its parents) if it does not exist.
    every_s : float
        ``interval_s`` [s], > 0.
    name : str
        The files' prefix: letters, digits, ``_``, ``-`` and ``.``.
    reference : (n0, dim) array [m], optional
        Positions at the start for ``displacement`` (:func:`ball_fields`); default: the
        positions at the first frame.
    """

    def __init__(self, directory, every_s=0.05, name="frame", reference=None):
        self.interval_s = checked_number("VtkSeries", "every_s", every_s, low=0.0,
                                         low_inclusive=False, fix="Give seconds > 0.")
        if not (isinstance(name, str) and name and
                all(c.isalnum() or c in "_-." for c in name) and not name.startswith(".")):
            raise InputError(f"VtkSeries: name={name!r} must be a plain file prefix "
                             "(letters, digits, '_', '-', '.'), e.g. 'frame'.")
        self._meshio, = require_extra("vtk", _NEEDED_BY)
        self.directory = pathlib.Path(directory)
        if self.directory.exists() and not self.directory.is_dir():
            raise InputError(f"VtkSeries: directory={str(directory)!r} is a file; "
                             "give a folder for the frames.")
        self.directory.mkdir(parents=True, exist_ok=True)
        self.name = name
        self.reference = reference
        self.frames = []          # (time [s], VtkFiles)

    @property
    def pvd(self):
        """The collections: :data:`VtkFiles` of the two ``.pvd`` paths."""
        return VtkFiles(*(self.directory / f"{self.name}_{part}.pvd" for part in
                          ("balls", "walls")))

    def __call__(self, sim):
        """Write a frame at ``sim.time`` and the collections; returns None."""
        _check_sim(sim, "VtkSeries")
        if self.reference is None:
            ref = np.full((int(ball_ids(sim).max(initial=-1)) + 1, sim.dim), np.nan)
            ref[ball_ids(sim)] = sim.balls.pos
            self.reference = ref
        stem = self.directory / f"{self.name}_{len(self.frames):05d}"
        self.frames.append((sim.time, _write_pair(self._meshio, sim, stem, self.reference)))
        for k, path in enumerate(self.pvd):
            write_pvd(path, [(t, files[k].name) for t, files in self.frames])

    def due(self, sim):
        """Whether ``interval_s`` has passed since the last frame (or none is written)."""
        return not self.frames or sim.time >= self.frames[-1][0] + self.interval_s * (1 - 1e-9)

    def callback(self):
        """A callback for ``Simulation.run``: writes a frame when :meth:`due`, returns None
        (never stops the run)."""
        def write_when_due(sim):
            if self.due(sim):
                self(sim)
        return write_when_due

    def finish(self, sim):
        """Write the last frame (unless one at ``sim.time`` exists); returns :attr:`pvd`."""
        if not self.frames or self.frames[-1][0] != sim.time:
            self(sim)
        return self.pvd
