"""Draw balls as circles: 2D discs, or 3D spheres seen along the y axis (x-z section)."""
import numpy as np


def plot_balls(pos, radius, color=None, ax=None, cmap="viridis", walls=(), label=None,
               colorbar=True, ylabel=None):
    """Draw balls as circles on a matplotlib axis; returns the axis.

    Parameters
    ----------
    pos : (n, 2) or (n, 3) array [m]; 3D balls are drawn in the x-z plane.
    radius : (n,) array [m]
    color : (n,) array, optional
        Values mapped through ``cmap`` (e.g. displacement).
    walls : sequence of (k, dim, dim) facet arrays, drawn as lines (2D) or outlines.
    ylabel : str, optional
        Vertical axis label (default "y [m]" in 2D, "z [m]" in 3D).
    """
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    pos = np.asarray(pos)
    xy = pos[:, [0, -1]]
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(8, 5))
    patches = [Circle((x, y), r) for (x, y), r in zip(xy, radius)]
    coll = PatchCollection(patches, cmap=cmap, linewidths=0)
    if color is not None:
        coll.set_array(np.asarray(color))
    else:
        coll.set_facecolor("tab:orange")
    ax.add_collection(coll)
    for facets in walls:
        for f in np.asarray(facets):
            pts = f[:, [0, -1]]
            ax.plot(np.append(pts[:, 0], pts[0, 0]), np.append(pts[:, 1], pts[0, 1]),
                    color="k", lw=1.0)
    if color is not None and colorbar:
        ax.figure.colorbar(coll, ax=ax, label=label)
    lo = (xy - radius[:, None]).min(axis=0)
    hi = (xy + radius[:, None]).max(axis=0)
    pad = 0.05 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel(ylabel or ("z [m]" if pos.shape[1] == 3 else "y [m]"))
    return ax
