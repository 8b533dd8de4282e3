"""Walls: rigid sets of facets (segments in 2D, triangles in 3D) that move as prescribed.

Walls have no mass; their motion is given by the user (a constant velocity, a function of
time, a removal time). Helpers build the shapes the source study needs: an axis-aligned box
(the model box, Fig. 5) and a plane baffle. A :class:`Wall` is validated and immutable;
:class:`WallSet` is the walls' state in a running simulation (where the facets are now,
which walls are still in, how far they moved since the last neighbour build).
"""
import math

import numpy as np

from .errors import InputError, checked_array, checked_int, checked_number


class Wall:
    """A rigid wall made of facets, with a prescribed translational velocity.

    Parameters
    ----------
    facets : (k, dim, dim) array [m]
        ``k`` facets of ``dim`` vertices each: segments (2D) or triangles (3D).
    velocity : sequence of dim floats, or callable ``t -> velocity``, optional
        Translational velocity [m/s] (default at rest); a callable is evaluated every step.
    remove_at : float, optional
        Time [s] at which the wall disappears (e.g. a baffle pulled out instantly).
    name : str, optional

    Examples
    --------
    >>> floor = Wall([[[0.0, 0.0], [1.0, 0.0]]], name="floor")
    >>> floor.dim, floor.n_facets
    (2, 1)
    """

    def __init__(self, facets, velocity=None, remove_at=None, name=None):
        owner = f"Wall {name or ''}".rstrip()
        facets = checked_array(owner, "facets", facets, items="facets")
        if facets.ndim != 3 or facets.shape[1] != facets.shape[2] or facets.shape[1] not in (2, 3):
            raise InputError(
                f"Wall {name or ''}: facets must have shape (k, 2, 2) for 2D segments or "
                f"(k, 3, 3) for 3D triangles; got {facets.shape}.")
        if facets.shape[0] == 0:
            raise InputError(f"Wall {name or ''}: a wall needs at least one facet.")
        facets.flags.writeable = False
        setattr_ = super().__setattr__
        setattr_("dim", facets.shape[1])
        setattr_("facets", facets)
        setattr_("name", name)
        self._check_degenerate()
        if callable(velocity):
            setattr_("velocity_function", velocity)
            setattr_("_velocity", self._checked_velocity(velocity(0.0)))
        else:
            setattr_("velocity_function", None)
            v = np.array(self._checked_velocity(
                np.zeros(self.dim) if velocity is None else velocity))
            v.flags.writeable = False
            setattr_("_velocity", v)
        if remove_at is not None:
            remove_at = checked_number(owner, "remove_at", remove_at, low=0.0,
                                       fix="Give a finite time >= 0 [s].")
        setattr_("remove_at", remove_at)

    def __setattr__(self, name, value):
        raise AttributeError(f"Wall is immutable: build a new one (e.g. "
                             f"gr.walls.baffle(..., velocity=...)) instead of setting {name}.")

    @property
    def moving(self):
        """True when the wall has a velocity function or a non-zero velocity."""
        return self.velocity_function is not None or bool(np.any(self._velocity != 0))

    @property
    def n_facets(self):
        return self.facets.shape[0]

    def velocity(self, t):
        """Velocity [m/s] at time ``t`` [s]."""
        if self.velocity_function is None:
            return self._velocity
        return self._checked_velocity(self.velocity_function(t))

    def _checked_velocity(self, v):
        return checked_array(f"Wall {self.name or ''}".rstrip(), "velocity", v,
                             shape=(self.dim,), fix=f"Give {self.dim} finite numbers [m/s].")

    def _check_degenerate(self):
        f = self.facets
        scale = max(np.abs(f).max(), 1e-300)
        if self.dim == 2:
            size = np.linalg.norm(f[:, 1] - f[:, 0], axis=1)
            bad = np.flatnonzero(size <= 1e-12 * scale)
            what = "zero length"
        else:
            # a shape test (sine of the sharpest angle), plus coordinate round-off: a small
            # facet far from the origin is as good as one near it
            edges = np.stack([f[:, 1] - f[:, 0], f[:, 2] - f[:, 1], f[:, 0] - f[:, 2]], axis=1)
            longest = np.linalg.norm(edges, axis=2).max(axis=1)
            size = np.linalg.norm(np.cross(f[:, 1] - f[:, 0], f[:, 2] - f[:, 0]), axis=1)
            bad = np.flatnonzero(size <= 1e-12 * longest * (longest + scale))
            what = "zero area (collinear vertices)"
        if bad.size:
            raise InputError(f"Wall {self.name or ''}: facets {bad.tolist()} have {what}; "
                             "remove them or fix their vertices.")

    def __repr__(self):
        return f"Wall(name={self.name!r}, dim={self.dim}, facets={self.n_facets})"


def _rectangle(corner, u, v):
    """Two triangles spanning the rectangle corner, corner+u, corner+u+v, corner+v."""
    a, b, c, d = corner, corner + u, corner + u + v, corner + v
    return [[a, b, c], [a, c, d]]


def box(lo, hi, open_top=True, name="box"):
    """An axis-aligned box from corner ``lo`` to ``hi`` [m] (the model box of Fig. 5).

    2D: floor, left and right sides (and a lid unless ``open_top``). 3D: the same as
    rectangles of two triangles each, plus front and back. The last axis is vertical.
    """
    lo = checked_array("box", "lo", lo)
    hi = checked_array("box", "hi", hi)
    if lo.shape != hi.shape or lo.shape not in ((2,), (3,)):
        raise InputError(f"box: lo and hi must both have 2 (2D) or 3 (3D) coordinates; "
                         f"got {lo.shape} and {hi.shape}.")
    if np.any(hi <= lo):
        raise InputError(f"box: need hi > lo on every axis; got lo={lo}, hi={hi}.")
    if lo.size == 2:
        (x0, y0), (x1, y1) = lo, hi
        facets = [[[x0, y0], [x1, y0]], [[x0, y1], [x0, y0]], [[x1, y0], [x1, y1]]]
        if not open_top:
            facets.append([[x1, y1], [x0, y1]])
        return Wall(facets, name=name)
    size = hi - lo
    ex, ey, ez = np.diag(size)
    facets = []
    facets += _rectangle(lo, ex, ey)                  # floor
    facets += _rectangle(lo, ey, ez)                  # x = lo
    facets += _rectangle(lo + ex, ey, ez)             # x = hi
    facets += _rectangle(lo, ex, ez)                  # y = lo
    facets += _rectangle(lo + ey, ex, ez)             # y = hi
    if not open_top:
        facets += _rectangle(lo + ez, ex, ey)
    return Wall(facets, name=name)


def baffle(x, lo, hi, velocity=None, remove_at=None, name="baffle"):
    """A plane baffle normal to the first axis at ``x`` [m], spanning ``lo``..``hi``.

    ``lo``/``hi`` are the extents of the remaining axes: ``(z0,)``/``(z1,)`` in 2D or
    ``(y0, z0)``/``(y1, z1)`` in 3D. Use ``remove_at`` for an instant withdrawal, or
    ``velocity`` (e.g. ``lift(speed)``) to pull it out.
    """
    x = checked_number("baffle", "x", x, fix="Give the baffle's position [m].")
    lo = np.atleast_1d(checked_array("baffle", "lo", lo))
    hi = np.atleast_1d(checked_array("baffle", "hi", hi))
    if lo.shape != hi.shape or lo.size not in (1, 2) or np.any(hi <= lo):
        raise InputError("baffle: lo/hi are the extents of the other axes, (z,) in 2D or "
                         f"(y, z) in 3D, with hi > lo; got lo={lo}, hi={hi}.")
    if lo.size == 1:
        facets = [[[x, lo[0]], [x, hi[0]]]]
    else:
        corner = np.array([x, lo[0], lo[1]])
        facets = _rectangle(corner, np.array([0, hi[0] - lo[0], 0.0]),
                            np.array([0, 0, hi[1] - lo[1]]))
    return Wall(facets, velocity=velocity, remove_at=remove_at, name=name)


class lift:
    """A velocity function moving a wall up (last axis) at ``speed`` [m/s] from ``start``
    [s] (a class, so that a scene using it can be pickled)."""

    def __init__(self, speed, dim, start=0.0):
        dim = checked_int("lift", "dim", dim, low=2, high=3, fix="Use 2 or 3.")
        self.up = np.zeros(dim)
        self.up[-1] = checked_number("lift", "speed", speed, fix="Give a speed [m/s].")
        self.rest = np.zeros(dim)
        self.start = checked_number("lift", "start", start, fix="Give a time [s].")

    def __call__(self, t):
        return self.up if t >= self.start else self.rest


class WallSet:
    """The walls of a running simulation: facets where they are now, and their motion.

    Attributes
    ----------
    walls : list of Wall
    facets : (k, dim, dim) [m]
        Every wall's facets, moved with the walls.
    facet_wall : (k,) int
        The wall of each facet.
    on : (n_walls,) bool, facet_on : (k,) bool
        Walls (facets) still in the scene.
    velocity : (n_walls, dim) [m/s]
        Each wall's velocity over the current step.
    moved : float [m]
        An upper bound on how far any facet moved since the last neighbour build.
    """

    def __init__(self, walls, dim):
        self.walls = list(walls)
        self.dim = dim
        if walls:
            self.facets = np.ascontiguousarray(np.concatenate([w.facets for w in walls]))
            self.facet_wall = np.concatenate(
                [np.full(w.n_facets, k, dtype=np.int64) for k, w in enumerate(walls)])
        else:
            self.facets = np.zeros((0, dim, dim))
            self.facet_wall = np.zeros(0, dtype=np.int64)
        self.on = np.ones(len(walls), dtype=bool)
        self.facet_on = np.ones(self.facets.shape[0], dtype=np.bool_)
        self.velocity = np.array([w.velocity(0.0) for w in walls]).reshape(len(walls), dim)
        self.moving = any(w.moving for w in walls)
        self.moved = 0.0

    @property
    def n_facets(self):
        return self.facets.shape[0]

    def __len__(self):
        return len(self.walls)

    def __iter__(self):
        return iter(self.walls)

    def __getitem__(self, index):
        """The :class:`Wall` ``index`` as it was given (its facets where they started)."""
        return self.walls[index]

    def arrays(self):
        """``(facets, facet_wall, velocity)`` for the ball-facet kernel."""
        return self.facets, self.facet_wall, self.velocity

    def advance(self, time, dt):
        """Move the walls over the step that ended at ``time`` [s]; returns the walls whose
        removal time has come."""
        if self.moving:
            for w, wall in enumerate(self.walls):
                if self.on[w]:
                    self.velocity[w] = wall.velocity(time - dt)
            if self.n_facets:
                self.facets += (self.velocity[self.facet_wall] * dt)[:, None, :]
                self.moved += float(np.abs(self.velocity).max()) * dt * math.sqrt(self.dim)
        return [w for w, wall in enumerate(self.walls)
                if self.on[w] and wall.remove_at is not None and time >= wall.remove_at]

    def remove(self, index):
        """Take wall ``index`` out (its facets no longer touch anything)."""
        self.on[index] = False
        self.facet_on[self.facet_wall == index] = False
        self.velocity[index] = 0.0
