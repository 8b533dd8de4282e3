"""Scene: what exists. Balls as a validated structure of arrays, walls, gravity, domain.

Every input is checked when it is added, so that a compiled kernel never sees a bad value.
Balls are the pieces every body is made of: a clump (:mod:`granular.clumps`) is a rigid
group of pebbles, which are balls of these arrays.
"""
from collections import namedtuple

import numpy as np

from . import _vec, clumps
from .errors import InputError, checked_array, checked_int, checked_number
from .walls import Wall


#: The ball arrays as the compiled kernels receive them (one record instead of a list).
BallArrays = namedtuple("BallArrays", "pos vel omega radius mass inertia fixed force torque")


class Balls:
    """Ball state as plain arrays (structure of arrays), SI units.

    Attributes
    ----------
    pos : (n, dim) [m]
    vel : (n, dim) [m/s]
    omega : (n,) in 2D or (n, 3) in 3D [rad/s]
    radius, density, mass, inertia : (n,) [m], [kg/m^3], [kg], [kg m^2]
        2D discs have unit thickness (PFC2D): m = rho pi R^2 * 1 m, I = m R^2 / 2;
        3D spheres: m = rho 4/3 pi R^3, I = 2/5 m R^2.
    fixed : (n,) bool
        Balls whose velocity and spin are held at their current values.
    force, torque : (n, dim), (n,) or (n, 3) [N], [N m]
        Total force (contacts and gravity) and moment at the current time.
    """

    def __init__(self, dim):
        self.dim = dim
        self.pos = np.zeros((0, dim))
        self.vel = np.zeros((0, dim))
        self.angular = np.zeros((0, _vec.angular_dim(dim)))
        self.radius = np.zeros(0)
        self.density = np.zeros(0)
        self.fixed = np.zeros(0, dtype=np.bool_)
        self.force = np.zeros((0, dim))
        self.torque_angular = np.zeros((0, _vec.angular_dim(dim)))
        self._update_mass()

    def __len__(self):
        return self.pos.shape[0]

    @property
    def n(self):
        return len(self)

    @property
    def omega(self):
        """Angular velocity [rad/s]: (n,) about z in 2D, (n, 3) in 3D (a writable view)."""
        return _vec.angular_view(self.angular, self.dim)

    @property
    def torque(self):
        """Moment [N m]: (n,) in 2D, (n, 3) in 3D."""
        return _vec.angular_view(self.torque_angular, self.dim)

    def arrays(self):
        """The state as the kernels take it: a plain tuple in :data:`BallArrays` order
        (``omega`` and ``torque`` as (n, 1) arrays in 2D). Made again only when an array
        was replaced (a plain tuple: numba types it faster than a named one)."""
        packed = self.__dict__.get("_arrays")
        if packed is None:
            packed = (self.pos, self.vel, self.angular, self.radius, self.mass, self.inertia,
                      self.fixed, self.force, self.torque_angular)
            self.__dict__["_arrays"] = packed
        return packed

    def __setattr__(self, name, value):
        self.__dict__.pop("_arrays", None)            # an array replaced: pack again
        super().__setattr__(name, value)

    def _update_mass(self):
        self.mass = self.density * _vec.ball_volume(self.radius, self.dim)
        self.inertia = _vec.inertia_factor(self.dim) * self.mass * self.radius**2

    def append(self, pos, vel, angular, radius, density, fixed):
        self.pos = np.concatenate([self.pos, pos])
        self.vel = np.concatenate([self.vel, vel])
        self.angular = np.concatenate([self.angular, angular])
        self.radius = np.concatenate([self.radius, radius])
        self.density = np.concatenate([self.density, density])
        self.fixed = np.concatenate([self.fixed, fixed])
        self.force = np.zeros_like(self.pos)
        self.torque_angular = np.zeros_like(self.angular)
        self._update_mass()

    def keep(self, mask):
        """Keep only the balls where ``mask`` is True (used when balls leave the domain)."""
        for name in ("pos", "vel", "angular", "radius", "density", "fixed", "force",
                     "torque_angular"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[mask]))
        self._update_mass()

    def copy(self):
        other = Balls(self.dim)
        for name in ("pos", "vel", "angular", "radius", "density", "fixed", "force",
                     "torque_angular"):
            setattr(other, name, getattr(self, name).copy())
        other._update_mass()
        return other


def _per_ball(name, value, n, *, positive=True):
    arr = checked_array("add_balls", name, value, items="balls")
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise InputError(f"add_balls: {name} must be a number or an array of shape ({n},) "
                         f"(one per ball); got shape {arr.shape}.")
    if positive and np.any(arr <= 0):
        bad = np.flatnonzero(arr <= 0)[:5].tolist()
        raise InputError(f"add_balls: {name} must be > 0; balls {bad} have "
                         f"{arr[bad].tolist()}. Use positive SI values ({_UNITS[name]}).")
    return arr


_UNITS = {"radius": "m", "density": "kg/m^3"}


def _vectors(name, value, n, width, shape_text):
    if value is None:
        return np.zeros((n, width))
    arr = checked_array("add_balls", name, value, items="balls")
    if arr.shape == (width,) and n != width:
        arr = np.broadcast_to(arr, (n, width))
    if width == 1 and arr.shape == (n,):
        arr = arr.reshape(n, 1)
    if arr.shape != (n, width):
        raise InputError(f"add_balls: {name} must have shape {shape_text}; got {arr.shape}.")
    return np.array(arr, dtype=float)


def _check_mass(radius, density, dim, owner="add_balls"):
    """Refuse balls whose mass or moment of inertia is 0 or inf in floating point (the
    automatic timestep sqrt(m / k) would be 0 or inf)."""
    with np.errstate(over="ignore", under="ignore"):
        mass = density * _vec.ball_volume(radius, dim)
        inertia = _vec.inertia_factor(dim) * mass * radius**2
    bad = np.flatnonzero(~((mass > 0) & np.isfinite(mass) & (inertia > 0) & np.isfinite(inertia)))
    if bad.size:
        b = bad[:5]
        raise InputError(f"{owner}: balls {b.tolist()} (radius {radius[b].tolist()} m, "
                         f"density {density[b].tolist()} kg/m^3) have a mass or moment of "
                         "inertia that is 0 or inf in floating point; use SI units (metres, "
                         "kg/m^3) and radii and densities of physical size.")


def _flags(name, value, n):
    flags = checked_array("add_balls", name, value, dtype=bool, finite=False)
    if flags.ndim == 0:
        flags = np.full(n, bool(flags))
    if flags.shape != (n,):
        raise InputError(f"add_balls: {name} must be True/False or an array of shape ({n},) "
                         f"(one flag per ball); got shape {flags.shape}.")
    return flags


def _checked_domain(domain, dim):
    """``(lo, hi)`` as two finite (dim,) arrays with hi > lo on every axis."""
    fix = f"Give domain=(lo, hi), each of {dim} finite coordinates [m], with hi > lo."
    try:
        lo, hi = domain
    except (TypeError, ValueError):
        raise InputError(f"Scene: domain={domain!r} is not a pair (lo, hi). {fix}") from None
    lo = checked_array("Scene", "domain lo", lo, shape=(dim,), fix=fix)
    hi = checked_array("Scene", "domain hi", hi, shape=(dim,), fix=fix)
    if np.any(hi <= lo):
        raise InputError(f"Scene: domain hi={hi.tolist()} is not above lo={lo.tolist()} on "
                         f"every axis. {fix}")
    return lo, hi


class Scene:
    """Everything that exists in a model: balls, walls, gravity and the model domain.

    Parameters
    ----------
    dim : {2, 3}
        2: discs of unit thickness in the x-y plane (gravity along -y); 3: spheres.
    gravity : sequence of dim floats [m/s^2]
        Default ``(0, -9.81)`` in 2D and ``(0, 0, -9.81)`` in 3D.
    domain : (lo, hi), optional
        The model domain [m]. Bodies cannot leave it: a ball that does is removed or stops
        the run (``Simulation(on_exit=...)``). Default: the bounding box of the walls and
        the balls added so far, enlarged by 10 % of its size on every side.
    rotation : bool
        Whether balls rotate (default True). ``False`` skips all rotational work.

    Examples
    --------
    >>> import granular as gr
    >>> scene = gr.Scene(dim=2)
    >>> ids = scene.add_balls([[0.0, 0.1]], radius=0.01, density=2500.0)
    >>> scene.balls.mass.round(5)
    array([0.7854])
    """

    def __init__(self, dim, gravity=None, domain=None, rotation=True):
        self.dim = dim = checked_int("Scene", "dim", dim, low=2, high=3,
                                     fix="Use 2 (discs) or 3 (spheres).")
        if gravity is None:
            gravity = _vec.vertical(-9.81, dim)
        self.gravity = checked_array("Scene", "gravity", gravity, shape=(dim,),
                                     fix=f"Give {dim} finite numbers [m/s^2] for dim={dim}.")
        if not isinstance(rotation, (bool, np.bool_)):
            raise InputError(f"Scene: rotation={rotation!r} must be True or False.")
        self.rotation = bool(rotation)
        self.balls = Balls(self.dim)
        #: The clumps (:class:`~granular.clumps.ClumpSet`); their pebbles are in ``balls``.
        self.clumps = clumps.ClumpSet(self.dim)
        #: The bonds of clusters: (pairs (k, 2), property rows (k, 6)) per cluster.
        self.bonds = []
        self.walls = []
        self._domain = None
        if domain is not None:
            self._domain = _checked_domain(domain, dim)

    def add_balls(self, pos, radius, density=2650.0, vel=None, omega=None, fixed=False):
        """Add balls; returns their indices.

        Parameters
        ----------
        pos : (n, dim) array [m]
        radius : float or (n,) array [m], > 0
        density : float or (n,) array [kg/m^3], > 0
        vel : (n, dim) array [m/s], optional
        omega : (n,) array (2D) or (n, 3) array (3D) [rad/s], optional
        fixed : bool or (n,) bool array
            Hold these balls' velocity and spin (they still move with it).
        """
        dim = self.dim
        pos = checked_array("add_balls", "pos", pos, items="balls")
        if pos.ndim == 1 and pos.shape == (dim,):
            pos = pos.reshape(1, dim)
        if pos.ndim != 2 or pos.shape[1] != dim:
            raise InputError(f"add_balls: pos must have shape (n, {dim}) for a {dim}D scene; "
                             f"got {pos.shape}.")
        n = pos.shape[0]
        if n == 0:
            raise InputError("add_balls: pos is empty; give at least one ball.")
        radius = _per_ball("radius", radius, n)
        density = _per_ball("density", density, n)
        _check_mass(radius, density, dim)
        vel = _vectors("vel", vel, n, dim, f"(n, {dim}) [m/s]")
        w = _vec.angular_dim(dim)
        omega = _vectors("omega", omega, n, w, "(n,) in 2D" if dim == 2 else "(n, 3) in 3D")
        fixed = _flags("fixed", fixed, n)
        first = len(self.balls)
        self.balls.append(pos, vel, omega, radius, density, fixed)
        return np.arange(first, first + n)

    def add_clump(self, pebble_pos, pebble_radius, density, vel=None, omega=None):
        """Add one rigid clump of pebbles given in scene coordinates; returns its index.

        Parameters
        ----------
        pebble_pos : (k, dim) array [m]
            Pebble centres; pebbles may overlap (the union's mass properties are used).
        pebble_radius : float or (k,) array [m]
        density : float [kg/m^3]
        vel : (dim,) array [m/s], optional
            Velocity of the centroid.
        omega : float (2D) or (3,) array (3D) [rad/s], optional
        """
        owner = "add_clump"
        pebble_pos = checked_array(owner, "pebble_pos", pebble_pos, shape=(None, self.dim),
                                   shape_text=f"(k, {self.dim})", items="pebbles")
        pebble_radius = checked_array(owner, "pebble_radius", pebble_radius, items="pebbles")
        density = checked_number(owner, "density", density, low=0.0, low_inclusive=False,
                                 fix="Give a density > 0 [kg/m^3].")
        if pebble_radius.shape in ((), (len(pebble_pos),)) and np.all(pebble_radius > 0):
            _check_mass(np.broadcast_to(pebble_radius, (len(pebble_pos),)),
                        np.full(len(pebble_pos), density), self.dim, owner)
        vel, omega = (None if v is None else checked_array(owner, name, v)
                      for name, v in (("vel", vel), ("omega", omega)))
        return clumps.add_clump(self, pebble_pos, pebble_radius, density, vel, omega)

    def add_clumps(self, template, pos, orientation=None, density=2650.0, vel=None,
                   omega=None, seed=0):
        """Place copies of a :class:`~granular.clumps.ClumpTemplate`; returns their indices.

        ``pos`` (n, dim): the centroids [m]. ``orientation``: 2D angles [rad]; 3D unit
        quaternions (w, x, y, z) or rotation matrices, template -> scene; None: uniformly
        random, from ``seed``. ``vel``, ``omega``: one for all or one per clump.
        """
        owner = "add_clumps"
        pos = checked_array(owner, "pos", pos, items="clumps")
        orientation, vel, omega = (
            None if v is None else checked_array(owner, name, v, items="clumps")
            for name, v in (("orientation", orientation), ("vel", vel), ("omega", omega)))
        density = checked_number(owner, "density", density, low=0.0, low_inclusive=False,
                                 fix="Give a density > 0 [kg/m^3].")
        seed = checked_int(owner, "seed", seed, low=0)
        return clumps.add_clumps(self, template, pos, orientation, density, vel, omega, seed)

    def add_cluster(self, pos, radius, density, bond, gap=None, vel=None, omega=None):
        """Add a cluster: balls bonded by ``bond`` (a
        :class:`~granular.contact.bond.ParallelBond`) wherever two of them are closer than
        ``gap`` [m] (surface to surface; default 5 % of the smallest radius). Returns the
        balls' indices; the bonds are in ``sim.bonds`` once the simulation starts."""
        from .contact.bond import ParallelBond
        from .contact.state import owners_of
        from .neighbors import ball_pairs
        if not isinstance(bond, ParallelBond):
            raise InputError(f"add_cluster: bond must be a gr.ParallelBond(kn=..., ks=..., "
                             f"tensile=..., cohesion=...); got {type(bond).__name__}.")
        if gap is not None:
            gap = checked_number("add_cluster", "gap", gap, low=0.0,
                                 fix="Give a distance [m], surface to surface.")
        ids = self.add_balls(pos, radius, density, vel=vel, omega=omega)
        r = self.balls.radius[ids]
        gap = 0.05 * float(r.min()) if gap is None else gap
        row_start, other, _, _ = ball_pairs(self.balls.pos[ids], r, gap)
        i, j = owners_of(row_start), other.astype(np.int64)
        rows = np.tile(bond.row(), (len(i), 1))
        rows[:, 5] = bond.radius_factor * np.minimum(r[i], r[j])      # the cement's radius
        self.bonds.append((np.column_stack([ids[i], ids[j]]), rows))
        return ids

    def add_wall(self, wall):
        """Add a :class:`~granular.walls.Wall`; returns its index."""
        if not isinstance(wall, Wall):
            raise InputError(f"add_wall: expected a granular.walls.Wall, got {type(wall).__name__}. "
                             "Build one with gr.walls.box(...), gr.walls.baffle(...) or Wall(facets).")
        if wall.dim != self.dim:
            raise InputError(f"add_wall: wall {wall.name!r} is {wall.dim}D but the scene is "
                             f"{self.dim}D.")
        self.walls.append(wall)
        return len(self.walls) - 1

    @property
    def domain(self):
        """(lo, hi) of the model domain [m]."""
        if self._domain is not None:
            return self._domain
        pts = [w.facets.reshape(-1, self.dim) for w in self.walls]
        if len(self.balls):
            r = self.balls.radius[:, None]
            pts += [self.balls.pos - r, self.balls.pos + r]
        if not pts:
            return (np.full(self.dim, -1.0), np.full(self.dim, 1.0))
        allp = np.concatenate(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        pad = 0.1 * np.maximum(hi - lo, 1e-3)
        return (lo - pad, hi + pad)

    def __repr__(self):
        return (f"Scene(dim={self.dim}, balls={len(self.balls)}, clumps={len(self.clumps)}, "
                f"walls={len(self.walls)}, "
                f"gravity={self.gravity.tolist()})")
