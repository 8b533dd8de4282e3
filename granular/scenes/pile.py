"""A pile of balls in a box: balls on a jittered lattice that fall and settle.

Used by the demo (``granular demo``), by the benchmark and by tests of a dense pile.
"""
import numpy as np

from .. import walls
from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..scene import Scene


def lattice_pile(dim, n, radius=0.004, ratio=1.25, width=None, density=1600.0, seed=0,
                 gap=0.02):
    """A scene with ``n`` balls on a loose lattice inside an open box (floor at 0).

    Radii are uniform in ``[radius, ratio * radius]`` [m] (Table 1: Rmin = 4 mm, 1.25).
    ``width`` [m] is the box's inner width (default: a square-ish column footprint).
    """
    rng = np.random.default_rng(seed)
    r_max = radius * ratio
    pitch = 2.0 * r_max * (1.0 + gap)
    if width is None:
        per_row = int(np.ceil(n ** (1.0 / dim) * (1.5 if dim == 2 else 1.2)))
        width = per_row * pitch
    per_axis = max(int(width // pitch), 2)
    # Odd layers sit half a pitch across, over the pockets of the layer below, so that
    # the pile settles into a dense random packing instead of standing columns.
    layers = []
    count = 0
    while count < n:
        odd = len(layers) % 2
        ticks = (np.arange(per_axis - odd) + 0.5 + 0.5 * odd) * pitch
        grid = np.meshgrid(*([ticks] * (dim - 1)), indexing="ij")
        layer = np.stack([g.ravel() for g in grid]
                         + [np.full(grid[0].size, (len(layers) + 0.5) * pitch)], axis=1)
        layers.append(layer)
        count += layer.shape[0]
    pos = np.concatenate(layers)[:n]
    pos[:, :-1] += rng.uniform(-0.5, 0.5, size=(n, dim - 1)) * gap * pitch
    n_layers = len(layers)
    radii = rng.uniform(radius, r_max, size=n)
    scene = Scene(dim=dim)
    scene.add_balls(pos, radii, density=density)
    hi = np.full(dim, per_axis * pitch)
    hi[-1] = (n_layers + 2) * pitch
    scene.add_wall(walls.box(np.zeros(dim), hi))
    return scene


def settled_pile(dim, n, model=None, seed=0, time=None, local_damping=0.7, **kw):
    """Pour :func:`lattice_pile` and let it settle; returns the Simulation at rest."""
    scene = lattice_pile(dim, n, seed=seed, **kw)
    model = model or LinearModel(emod=1e6, kratio=1.0, fric=0.35)
    sim = Simulation(scene, model, local_damping=local_damping)
    height = scene.balls.pos[:, -1].max()
    sim.run(time=time if time is not None else 2.0 * np.sqrt(2 * height / 9.81) + 0.1)
    return sim
