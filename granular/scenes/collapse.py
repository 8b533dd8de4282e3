"""The source study's scenes (§II, Tables 1-3): the model box, sand columns, baffles.

Model box 1500 mm (x) x 400 mm (y, 3D only) x 1000 mm (z). The column stands against the
left wall, length L and height H; baffle 1 at x = L holds it until it is withdrawn.
Double-baffle cases keep baffle 2 at x = L + S. 2D scenes are the x-z section (discs).
"""
import math

import numpy as np

from .. import walls
from ..contact.linear import LinearModel
from ..cycle import Simulation
from ..scene import Scene

BOX_M = (1.5, 0.4, 1.0)

#: Table 1: mesoscale parameters.
TABLE1 = dict(r_min=0.004, ratio=1.25, emod=1e6, kratio=1.0, fric=0.35, density=1600.0)

#: Tables 2-3: case -> (particles, L [m], H [m], S [m] or None).
CASES = {
    1: (26961, 0.2, 0.2, None),
    2: (53891, 0.2, 0.4, None),
    3: (80800, 0.2, 0.6, None),
    4: (53968, 0.4, 0.2, None),
    5: (50533, 0.2, 0.4, 0.2),
    6: (79384, 0.2, 0.6, 0.31),
}

#: Table 4 (cases 1-4): height [mm], length [mm], inclination [deg]; simulation and test.
TABLE4 = {
    1: dict(sim=(173, 461, 23.4), test=(200, 420, 29.5)),
    2: dict(sim=(269, 577, 27.3), test=(310, 620, 26.5)),
    3: dict(sim=(343, 876, 23.1), test=(380, 920, 22.0)),
    4: dict(sim=(196, 647, 26.9), test=(200, 650, 27.0)),
}

#: Table 5 (cases 5-6): sand height at baffle 2 [mm], inclination [deg] (PFC prediction).
TABLE5 = {5: (111, 24.0), 6: (128, 25.5)}


def case_geometry(case, length=None, height=None):
    """(L, H, S) [m] of a case, with optional custom L and H."""
    if case not in CASES:
        raise ValueError(f"case={case!r}: the source study has cases 1-6 (Tables 2-3).")
    _, L, H, S = CASES[case]
    return (L if length is None else float(length), H if height is None else float(height), S)


def column_walls(dim, L, S=None, box=BOX_M):
    """The model box, baffle 1 at x = L and (cases 5-6) baffle 2 at x = L + S."""
    width, top = box[1], box[2]
    if dim == 2:
        lo, hi = (0.0, 0.0), (box[0], top)
        span_lo, span_hi = (0.0,), (top,)
    else:
        lo, hi = (0.0, 0.0, 0.0), box
        span_lo, span_hi = (0.0, 0.0), (width, top)
    out = [walls.box(lo, hi, name="box"),
           walls.baffle(L, span_lo, span_hi, name="baffle 1")]
    if S is not None:
        out.append(walls.baffle(L + S, span_lo, span_hi, name="baffle 2"))
    return out


def pack_column(dim, L, H, r_min=TABLE1["r_min"], ratio=TABLE1["ratio"],
                density=TABLE1["density"], seed=0, width=BOX_M[1], settle_model=None,
                progress=False):
    """A settled, dense, random column of balls filling [0, L] x [0, width] x [0, H].

    Balls with radii uniform in [r_min, ratio r_min] are placed on a loose staggered
    lattice up to about 1.6 H, poured frictionless (for a dense packing) into the column
    between the left wall and baffle 1, settled with local damping, then every ball whose
    top is above H is removed and the rest settles again. Deterministic for a seed.

    Returns ``(pos, radius)``.
    """
    rng = np.random.default_rng(seed)
    r_max = r_min * ratio
    pitch = 2.0 * r_max * 1.02
    extent = [L] + ([width] if dim == 3 else [])
    per_axis = [max(int(e // pitch), 1) for e in extent]
    fill_height = 1.6 * H
    layers = []
    z = 0.5 * pitch
    k = 0
    while z < fill_height:
        odd = k % 2
        ticks = [(np.arange(max(p - odd, 1)) + 0.5 + 0.5 * odd) * pitch for p in per_axis]
        grid = np.meshgrid(*ticks, indexing="ij")
        layer = np.stack([g.ravel() for g in grid] + [np.full(grid[0].size, z)], axis=1)
        layers.append(layer)
        z += pitch
        k += 1
    pos = np.concatenate(layers)
    pos[:, :-1] += rng.uniform(-0.01, 0.01, size=(len(pos), dim - 1)) * pitch
    radius = rng.uniform(r_min, r_max, size=len(pos))
    model = settle_model or LinearModel(emod=TABLE1["emod"], kratio=TABLE1["kratio"], fric=0.0)
    top = fill_height + 2 * pitch
    box_hi = (L, top) if dim == 2 else (L, width, top)

    def settle(p, r, seconds):
        scene = Scene(dim=dim)
        scene.add_balls(p, r, density=density)
        scene.add_wall(walls.box(np.zeros(dim), box_hi, name="column"))
        sim = Simulation(scene, model, local_damping=0.7, max_initial_overlap=0.5)
        sim.run(time=seconds, progress=progress)
        return sim.balls.pos.copy()

    fall = math.sqrt(2.0 * fill_height / 9.81)
    pos = settle(pos, radius, 2.0 * fall + 0.2)
    keep = pos[:, -1] + radius <= H
    pos, radius = pos[keep], radius[keep]
    pos = settle(pos, radius, 0.3)
    return pos, radius


def column_scene(case=1, dim=2, scale=1.0, length=None, height=None, seed=0,
                 rotation=True, progress=False):
    """The scene of a case: box, baffles and a settled column (baffle 1 still in place).

    ``scale`` multiplies the ball radii (``scale > 1``: fewer, larger balls).
    Returns ``(scene, info)`` with ``info = dict(L, H, S, porosity, ...)``.
    """
    L, H, S = case_geometry(case, length, height)
    r_min = TABLE1["r_min"] * scale
    pos, radius = pack_column(dim, L, H, r_min=r_min, seed=seed, progress=progress)
    scene = Scene(dim=dim, rotation=rotation)
    scene.add_balls(pos, radius, density=TABLE1["density"])
    for w in column_walls(dim, L, S):
        scene.add_wall(w)
    solid = scene.balls.mass.sum() / TABLE1["density"]
    volume = L * H * (BOX_M[1] if dim == 3 else 1.0)
    info = dict(case=case, dim=dim, L=L, H=H, S=S, scale=scale, seed=seed,
                particles=len(radius), porosity=1.0 - solid / volume,
                paper_particles=CASES[case][0] if length is None and height is None else None)
    return scene, info
