"""A settled column of clumps: grains of shape packed as PFC builds them, by settling.

The clumps are first inscribed in the balls of a dense ball packing, one clump per ball
(each with the ball's centre, scaled to reach the ball's radius from its centroid and
turned at random): they cannot overlap, but they fill only a fraction of each ball
(half, for the 1.5 dumbbell). So that packing is made taller than the column, by the
inverse of that fraction and some headroom. The clumps then settle under gravity,
frictionless (for a dense packing, as the balls' pour), in the column's footprint until
at rest, and every clump whose centroid lies above H is removed. What is left is a
column of height H at the porosity of settled grains of that shape, not of inscribed
ones.
"""
import math
import os
import warnings

import numpy as np

from .. import walls
from .._vec import ball_volume
from ..clumps import _orientations, _principal, add_clumps, rotation_of
from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..errors import InputError
from ..running import steps_in
from ..scene import Scene

#: The settling column's height over the height the inscribed clumps' solid needs: the
#: settled clumps must still reach H everywhere.
HEADROOM = 1.2


def pack_clump_column(dim, L, H, template, pack_balls, stiffness, density, seed=0,
                      width=0.4, progress=False, threads=None, path=None):
    """A settled column of clumps of ``template`` filling [0, L] (x [0, width]) x [0, H].

    ``pack_balls(height)`` makes the ball packing, as tall as asked, that the clumps are
    inscribed in (the collapse scenes give their ``pack_column``); ``stiffness`` is
    ``(emod [Pa], kratio)`` of the settling contacts. Returns ``(pos, turns, scale,
    porosity)``: the centroids (n, dim) [m], the turns of the template (n, dim, dim), the
    scale of each copy, and the column's porosity (the clumps' volume over the column's).
    With ``path``, the column is kept in that file and read back from it.
    """
    if path is not None and os.path.exists(path):
        with np.load(path) as f:
            return f["pos"], f["turns"], f["scale"], float(f["porosity"])
    inscribed = template.volume / float(ball_volume(template.reach, dim))
    tall = HEADROOM * H / inscribed
    ball_pos, ball_radius = pack_balls(tall)
    turns = _orientations(None, len(ball_radius), dim, seed)      # seeded, uniform
    scale = ball_radius / template.reach
    extent = (L, tall) if dim == 2 else (L, width, tall)
    pos, turns = _settle(template, ball_pos, turns, scale, density, extent, stiffness,
                         progress, threads)
    if pos[:, -1].max() < H:
        raise InputError(f"pack_clump_column: the settled clumps stay below H = {H:.4g} m; "
                         f"raise granular.scenes.clump_column.HEADROOM (now {HEADROOM}).")
    keep = pos[:, -1] <= H
    pos, turns, scale = pos[keep], turns[keep], scale[keep]
    column = L * H * (width if dim == 3 else 1.0)
    porosity = 1.0 - float(np.sum(template.volume * scale ** dim)) / column
    if path is not None:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp.npz"
        np.savez(tmp, pos=pos, turns=turns, scale=scale, porosity=porosity)
        os.replace(tmp, path)                    # atomic: parallel workers never see half
    return pos, turns, scale, porosity


def template_turns(clumps, template, added):
    """The turns of the template (n, dim, dim) that place ``clumps`` (``sim.clumps``, all
    copies of ``template``, added with turns ``added``) as they are now."""
    if clumps.dim == 2:
        return _orientations(clumps.orientation, len(clumps), 2, 0) @ added
    axes = _principal(template.inertia, 3)[1]
    return rotation_of(clumps.orientation) @ axes.T


def _settle(template, pos, turns, scale, density, extent, stiffness, progress, threads):
    """The inscribed clumps settle in a box of ``extent`` under gravity, frictionless,
    with the pour's local damping (0.3), until their RMS speed is below 1 % of the
    free-fall speed over the smallest pebble (at least the time the top takes to fall by
    half the box, at most three times that). Returns (centroids, turns) at rest."""
    dim = len(extent)
    scene = Scene(dim=dim)
    add_clumps(scene, template, pos, turns if dim == 3 else np.arctan2(turns[:, 1, 0],
                                                                      turns[:, 0, 0]),
               density, None, None, 0, scale=scale)
    scene.add_wall(walls.box(np.zeros(dim), extent, name="column"))
    emod, kratio = stiffness
    damping = 0.3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")              # the packing's own small overlaps
        sim = Simulation(scene, LinearModel(emod=emod, kratio=kratio, fric=0.0),
                         local_damping=damping, max_initial_overlap=0.5, threads=threads)
    fall = math.sqrt(extent[-1] / (9.81 * (1.0 - damping)))    # by half the box
    smallest = float(np.min(scene.balls.radius))
    v_rest = 0.01 * math.sqrt(2.0 * 9.81 * smallest)
    sim.run(time=fall, progress=progress)
    while sim.time < 3.0 * fall and \
            np.sqrt(np.mean(sim.clumps.vel ** 2) * dim) > v_rest:
        sim.run(steps=steps_in(0.05 * fall, sim.dt))
    return sim.clumps.pos.copy(), template_turns(sim.clumps, template, turns)
