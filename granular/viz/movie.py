"""A movie of a collapse, frame by frame as the paper's Fig. 8 shows it (``--movie``).

:class:`CollapseMovie` is a *watcher*: the loop that runs the collapse calls it every
``interval_s`` simulated seconds (``movie(sim)`` records a frame) and once at the end
(``movie.finish(sim)``); ``movie.write()`` then renders the frames with matplotlib's
animation writers (ffmpeg for ``.mp4``, Pillow for ``.gif``), balls drawn and coloured
by displacement as in :func:`granular.viz.collapse_figure` (the displacement since the
first frame recorded: in a resumed run, since the resume).

Memory: a frame keeps float32 copies of the balls' x-z positions, radii and
displacements (12 bytes a ball; radii shared while they do not change), so the 3D
case 3 at full size (78,922 spheres) costs about 1 MB a frame, 40 MB for a 2 s collapse
at 0.05 s a frame. ``max_frames`` caps the count: when it is reached every second
frame is dropped and from then on every second call is kept, so the movie stays evenly
spaced at twice the interval.
"""
import os

import numpy as np

from ..errors import InputError, checked_number
from .balls import plot_balls

#: The writers by file suffix (matplotlib.animation names).
WRITERS = {".mp4": "ffmpeg", ".gif": "pillow"}


class CollapseMovie:
    """Record frames of a running simulation and write them as a movie.

    Parameters
    ----------
    path : str or os.PathLike
        ``.mp4`` (needs ffmpeg: ``apt-get install ffmpeg``) or ``.gif`` (Pillow); its
        folder must exist. Checked here, before any run.
    every_s : float
        Simulated seconds between frames [s] (the loop reads :attr:`interval_s`).
    fps : float
        Frames per second of the movie (10 with ``every_s=0.05``: half speed).
    slab_m : float, optional
        3D only: draw the balls within this width [m] about the middle of the balls' y
        range (a slice); default: every ball, projected onto the x-z plane.
    title : str
        Put before the time in each frame's title.
    max_frames : int
        Cap on the frames kept (see the module's note on memory).
    dpi : float
        Resolution of the frames.
    """

    def __init__(self, path, every_s=0.05, fps=10.0, slab_m=None, title="collapse",
                 max_frames=2000, dpi=100):
        self.path = os.fspath(path) if isinstance(path, (str, os.PathLike)) else None
        if self.path is None:
            raise InputError(f"CollapseMovie: path={path!r} must be a file name ending in "
                             ".mp4 or .gif.")
        suffix = os.path.splitext(self.path)[1].lower()
        if suffix not in WRITERS:
            raise InputError(f"CollapseMovie: path={self.path!r} must end in .mp4 or .gif.")
        folder = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(folder):
            raise InputError(f"CollapseMovie: the folder {folder!r} of path={self.path!r} "
                             "does not exist; create it or write the movie elsewhere.")
        from matplotlib import animation
        if not animation.writers.is_available(WRITERS[suffix]):
            raise InputError(f"CollapseMovie: path={self.path!r} needs ffmpeg, which is not "
                             "installed: install it (apt-get install ffmpeg) or write a "
                             ".gif.")
        self.writer = WRITERS[suffix]
        self.interval_s = checked_number("CollapseMovie", "every_s", every_s, low=0.0,
                                         low_inclusive=False, fix="Give seconds > 0.")
        self.fps = checked_number("CollapseMovie", "fps", fps, low=0.0, low_inclusive=False)
        self.slab_m = None if slab_m is None else checked_number(
            "CollapseMovie", "slab_m", slab_m, low=0.0, low_inclusive=False)
        self.max_frames = int(checked_number("CollapseMovie", "max_frames", max_frames,
                                             low=2))
        self.dpi = checked_number("CollapseMovie", "dpi", dpi, low=10)
        self.title = str(title)
        self.frames = []          # (time, xz, radius, displacement, walls), float32
        self._start = None        # (positions, the removals seen) at the first frame
        self._stride, self._calls = 1, 0

    def __len__(self):
        return len(self.frames)

    def __call__(self, sim):
        """Record a frame of ``sim`` now (every second call once ``max_frames`` is hit)."""
        self._calls += 1
        if (self._calls - 1) % self._stride:
            return
        self.frames.append(self._frame(sim))
        if len(self.frames) >= self.max_frames:
            self.frames = self.frames[::2]
            self._stride *= 2

    def finish(self, sim):
        """Record the last frame, unless a frame of this very time is recorded already."""
        if not self.frames or self.frames[-1][0] != sim.time:
            self.frames.append(self._frame(sim))

    def _frame(self, sim):
        b = sim.balls
        pos = np.asarray(b.pos)
        if self._start is None:
            self._start = [pos.copy(), np.arange(len(pos)), len(getattr(sim, "removed", ()))]
        origin = self._origin(sim)
        disp = np.linalg.norm(pos - self._start[0][origin], axis=1)
        keep = self._in_slab(pos)
        radius = np.asarray(b.radius, dtype=np.float32)[keep]
        if self.frames and np.array_equal(self.frames[-1][2], radius):
            radius = self.frames[-1][2]
        walls = np.asarray(sim.walls.facets[sim.walls.facet_on])
        return (float(sim.time), pos[keep][:, [0, -1]].astype(np.float32), radius,
                (1e3 * disp[keep]).astype(np.float32), _edge_on(walls))

    def _origin(self, sim):
        """Each ball's index at the first frame, following the balls removed since."""
        removed = getattr(sim, "removed", [])
        for _, out in removed[self._start[2]:]:
            self._start[1] = np.delete(self._start[1], out)
        self._start[2] = len(removed)
        return self._start[1]

    def _in_slab(self, pos):
        if self.slab_m is None or pos.shape[1] != 3:
            return slice(None)
        y = self._start[0][:, 1]
        middle = 0.5 * (y.min() + y.max())
        return np.abs(pos[:, 1] - middle) <= 0.5 * self.slab_m

    def write(self):
        """Render the frames to :attr:`path` (Fig. 8's sequence, the time in each title);
        returns the path."""
        if not self.frames:
            raise InputError("CollapseMovie.write: no frame recorded; call movie(sim) "
                             "while the simulation runs (or movie.finish(sim)) first.")
        from matplotlib import animation
        fig, draw = self._canvas()
        writer = animation.writers[self.writer](fps=self.fps)
        with writer.saving(fig, self.path, dpi=self.dpi):
            for frame in self.frames:
                draw(frame)
                writer.grab_frame()
        return self.path

    def _canvas(self):
        """The figure, and the function that draws one frame on it."""
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        lo = np.min([(f[1] - f[2][:, None]).min(axis=0) for f in self.frames], axis=0)
        hi = np.max([(f[1] + f[2][:, None]).max(axis=0) for f in self.frames], axis=0)
        pad = 0.03 * float((hi - lo).max())
        vmax = max(float(max(f[3].max(initial=0.0) for f in self.frames)), 1e-9)
        span = hi - lo + 2 * pad
        width = 9.0
        height = min(max(0.8 * width * span[1] / span[0], 1.5) + 1.0, 8.0)
        fig = Figure(figsize=(width, height), layout="constrained")
        ax = fig.subplots()
        norm = Normalize(0.0, vmax)
        fig.colorbar(ScalarMappable(norm, "jet"), ax=ax, label="displacement [mm]", shrink=0.9)

        def draw(frame):
            t, xz, radius, disp, walls = frame
            ax.cla()
            plot_balls(xz, radius, color=disp, ax=ax, cmap="jet", walls=[walls],
                       colorbar=False, ylabel="z [m]")
            ax.collections[0].set_norm(norm)
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
            ax.set_title(f"{self.title}, t = {t:.2f} s")
        return fig, draw


def _edge_on(facets):
    """The x-z outlines of the facets seen edge-on from the y axis, float32 (k, m, 2).

    2D segments all are; of 3D triangles those whose normal has (almost) no y part (the
    floor, the end walls and baffles: the side walls would cover the view)."""
    if facets.shape[-1] == 2 or len(facets) == 0:
        return facets[:, :, [0, -1]].astype(np.float32)
    n = np.cross(facets[:, 1] - facets[:, 0], facets[:, 2] - facets[:, 0])
    size = np.linalg.norm(n, axis=1)
    keep = np.abs(n[:, 1]) <= 0.1 * np.where(size > 0, size, 1.0)
    return facets[keep][:, :, [0, 2]].astype(np.float32)
