"""Turn a state into the numbers the source study reports (Tables 4-5), "as the tools in PFC".

All lengths in metres; the last axis is vertical, the first is the flow direction. In 3D
the profile is averaged across the width (y).

Definitions (each a parameter, documented so results can be compared):

* **surface profile** h(x): in bins of width ``bin_width`` along x, the highest ball top
  (z + R) in each bin (3D: in each (x, y) cell, then averaged over y);
* **pile height**: the largest value of the profile;
* **deposit front**: the end of the first unbroken run of bins, starting at the left
  wall, whose mass per unit length (smoothed over ``smooth`` bins) is at least
  ``front_layers`` packed layers of balls; deposit beyond a gap does not count. A packed layer is a row of touching mean-size balls
  (2D) or a square mat of them across the box width (3D). With ``front_layers = 1.5`` a
  monolayer of balls rolling away and lone balls are not deposit;
* **inclination**: the angle of a least-squares line through the profile where it lies
  between ``fit_range`` fractions (default 15-85 %) of the pile height, right of its peak.
"""
import math

import numpy as np

from ._vec import ball_volume


def profile(pos, radius, bin_width, x_max, width_bins=1, y_range=None):
    """Surface profile: bin centres x [m] and heights h [m] (0 where a bin is empty)."""
    edges = np.arange(0.0, x_max + bin_width, bin_width)
    n_bins = len(edges) - 1
    top = pos[:, -1] + radius
    ix = np.clip((pos[:, 0] // bin_width).astype(int), 0, n_bins - 1)
    if pos.shape[1] == 2 or width_bins <= 1:
        h = np.zeros(n_bins)
        np.maximum.at(h, ix, top)
    else:
        y0, y1 = y_range
        iy = np.clip(((pos[:, 1] - y0) / (y1 - y0) * width_bins).astype(int), 0, width_bins - 1)
        cells = np.zeros((n_bins, width_bins))
        np.maximum.at(cells, (ix, iy), top)
        h = cells.mean(axis=1)
    return 0.5 * (edges[:-1] + edges[1:]), h


def mass_per_length(pos, mass, bin_width, x_max):
    """Mass per unit length along x [kg/m] in bins of ``bin_width``."""
    n_bins = int(math.ceil(x_max / bin_width))
    ix = np.clip((pos[:, 0] // bin_width).astype(int), 0, n_bins - 1)
    return np.bincount(ix, weights=mass, minlength=n_bins) / bin_width


def layer_mass_per_length(radius, density, dim, width=None):
    """Mass per unit length [kg/m] of one packed layer of mean-size balls.

    2D: a row of touching discs, rho pi R^2 / (2R). 3D: a square mat of touching spheres
    across ``width`` [m]: (width / 2R) spheres per 2R of length.
    """
    r = float(np.mean(radius))
    mass = float(np.mean(density)) * float(ball_volume(r, dim))
    per_length = 1 if dim == 2 else width / (2.0 * r)          # balls side by side
    return mass * per_length / (2.0 * r)


def deposit_front(x, m_per_length, layer, front_layers=1.5, smooth=3):
    """x [m] of the deposit front (see module docstring)."""
    kernel = np.ones(smooth) / smooth
    m = np.convolve(m_per_length, kernel, mode="same")
    above = m >= front_layers * layer
    if not above.any():
        return 0.0
    # The last bin of the first contiguous run of deposit that starts at the left wall.
    first = int(np.argmax(above))
    run_end = first
    while run_end + 1 < len(above) and above[run_end + 1]:
        run_end += 1
    bin_width = x[1] - x[0] if len(x) > 1 else 0.0
    return float(x[run_end] + 0.5 * bin_width)


def inclination(x, h, fit_range=(0.15, 0.85), x_end=None):
    """Angle [deg] of the free surface and the fitted line ``(slope, intercept, x0, x1)``.

    The fit uses the profile right of its peak (up to ``x_end`` if given) where
    ``fit_range[0] * H <= h <= fit_range[1] * H``, with H the peak height.
    """
    peak = int(np.argmax(h))
    H = h[peak]
    sel = np.zeros(len(x), dtype=bool)
    sel[peak:] = True
    if x_end is not None:
        sel &= x <= x_end
    sel &= (h >= fit_range[0] * H) & (h <= fit_range[1] * H)
    if sel.sum() < 2:
        return float("nan"), (float("nan"), float("nan"), float("nan"), float("nan"))
    slope, intercept = np.polyfit(x[sel], h[sel], 1)
    return (float(math.degrees(math.atan(abs(slope)))),
            (float(slope), float(intercept), float(x[sel].min()), float(x[sel].max())))


def centre_of_mass(pos, mass):
    """Centre of mass [m]."""
    return (pos * mass[:, None]).sum(axis=0) / mass.sum()
