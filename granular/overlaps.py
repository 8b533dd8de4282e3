"""Overlap checks: the packing a run starts from, and the contacts during it."""
import warnings

import numpy as np

from .errors import InputError, StabilityError
from .geometry import closest_paired

#: Initial overlaps above this fraction of the radius are reported with a warning (a
#: settled pile of Table 1's soft material already overlaps by a few per cent).
WARN_INITIAL_OVERLAP = 0.05


def initial_overlaps(balls, ball_contacts, facet_contacts, walls, limit):
    """Report (and refuse beyond ``limit``) the overlaps of the starting packing.

    Returns ``dict(count, max_ratio)`` of the ball pairs (ratio to the smaller radius).
    """
    view = ball_contacts.view(balls)
    i, j = view.pairs.T
    ratio = view.overlap / np.minimum(balls.radius[i], balls.radius[j])
    report = dict(count=int((ratio > 0).sum()),
                  max_ratio=float(ratio.max()) if ratio.size else 0.0)
    if ratio.size and ratio.max() > limit:
        k = int(np.argmax(ratio))
        raise InputError(
            f"Simulation: balls {i[k]} and {j[k]} start overlapping by "
            f"{ratio[k]:.2f} of the smaller radius (limit {limit}); "
            f"{int((ratio > limit).sum())} pairs exceed it. The packing was created too "
            "tight: space the balls further apart, shrink the radii, or raise "
            "max_initial_overlap if the stored energy is intended.")
    facet_of = facet_contacts.arrays.facet
    if facet_of.size:
        ball = facet_contacts.ball_of()
        q = closest_paired(balls.pos[ball], walls.facets, facet_of)
        wall_ratio = 1.0 - np.linalg.norm(q - balls.pos[ball], axis=1) / balls.radius[ball]
        wall_ratio[~walls.facet_on[facet_of]] = 0.0
        if wall_ratio.max() > limit:
            k = int(np.argmax(wall_ratio))
            w = int(walls.facet_wall[facet_of[k]])
            raise InputError(
                f"Simulation: ball {ball[k]} starts overlapping wall "
                f"{walls.walls[w].name or w} by {wall_ratio[k]:.2f} of its radius (limit "
                f"{limit}). Move the ball away from the wall (or the wall), shrink it, or "
                "raise max_initial_overlap if the stored energy is intended.")
        if wall_ratio.max() > WARN_INITIAL_OVERLAP:
            warnings.warn(f"Simulation: {int((wall_ratio > 0).sum())} balls start "
                          "overlapping walls, the largest by "
                          f"{wall_ratio.max():.3f} of its radius; their strain energy will "
                          "be released as motion.", stacklevel=4)
    if report["max_ratio"] > WARN_INITIAL_OVERLAP:
        warnings.warn(f"Simulation: {report['count']} ball pairs start overlapping, the "
                      f"largest by {report['max_ratio']:.3f} of the smaller radius; their "
                      "strain energy will be released as motion.", stacklevel=4)
    return report


def check_overlap(worst, limit, time):
    """Stop the run when a contact overlap exceeds ``limit`` x the smaller radius."""
    if worst > limit:
        raise StabilityError(
            f"t={time:.6g} s: a contact overlap reached {worst:.2f} of the ball "
            f"radius (limit {limit}). The contacts are too soft for these "
            "speeds or loads: raise emod/kn, lower the impact speed, or raise "
            "Simulation(max_overlap=...) if you mean it.")
