"""Clumps: rigid groups of pebbles, the source study's second kind of body (§1.1 (4)).

A clump is a rigid body whose surface is a set of pebbles (balls that may overlap and never
separate). Its mass, centroid and inertia tensor are those of the union of its pebbles
(:mod:`granular.massprops`), as PFC states them. The pebbles are balls of the scene's ball
arrays, so the contact detection and the force-displacement law are the balls' own; pairs
of pebbles of one clump are never contacts. The gather stage sums each pebble's force and
moment about the centroid onto its clump, and the clump moves by Eq. (11)–Eq. (14) with its
inertia tensor (:mod:`granular.rigid`); the pebbles follow.

Body frame: the principal axes of inertia through the centroid. ``orientation`` is the
unit quaternion (w, x, y, z) that turns the body frame into the scene frame (3D), or the
angle [rad] turned since the clump was added (2D).
"""
import numpy as np

from . import _vec
from .errors import InputError
from .massprops import mass_properties
from .rigid import clump_kernels

__all__ = ["ClumpTemplate", "ClumpSet", "Clumps", "quaternion_of", "rotation_of"]


def rotation_of(q):
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) = (w, x, y, z)."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def quaternion_of(R):
    """The unit quaternion (w, x, y, z), w >= 0, of a rotation matrix (3, 3)."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    candidates = [1 + t, 1 + 2 * R[0, 0] - t, 1 + 2 * R[1, 1] - t, 1 + 2 * R[2, 2] - t]
    k = int(np.argmax(candidates))
    s = 2.0 * np.sqrt(candidates[k])
    if k == 0:
        q = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif k == 1:
        q = [(R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif k == 2:
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s]
    else:
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4]
    q = np.array(q)
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)


def _principal(inertia, dim):
    """(principal moments (3,), body -> scene rotation (dim, dim)) of an inertia tensor;
    in 2D the body frame is the scene frame and only the third moment (about z) counts."""
    if dim == 2:
        return np.array([1.0, 1.0, float(inertia)]), np.eye(2)
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


class ClumpTemplate:
    """A clump's shape in body coordinates, to place many copies with
    :meth:`Scene.add_clumps <granular.scene.Scene.add_clumps>`.

    Parameters
    ----------
    pebble_pos : (k, dim) array [m]
        Pebble centres in the template's own coordinates (any origin).
    pebble_radius : float or (k,) array [m]

    Attributes
    ----------
    volume, centroid, inertia : per unit density (2D: per metre of thickness), from
        :func:`granular.massprops.mass_properties`; ``method`` says how they were computed.
    """

    def __init__(self, pebble_pos, pebble_radius):
        pos = np.asarray(pebble_pos, dtype=float)
        self.volume, self.centroid, self.inertia, self.method = mass_properties(
            pos, pebble_radius, 1.0)
        self.dim = pos.shape[1]
        self.pebble_pos = pos
        self.pebble_radius = np.broadcast_to(np.asarray(pebble_radius, dtype=float),
                                             (pos.shape[0],)).copy()
        r = np.linalg.norm(pos - self.centroid, axis=1) + self.pebble_radius
        #: Largest distance of the surface from the centroid [m].
        self.reach = float(r.max())

    def aspect_ratio(self):
        """Length over width: the template's extent along its principal axes of the
        pebble centres' spread, longest over shortest (1 for one pebble)."""
        offsets = self.pebble_pos - self.centroid
        axes = np.linalg.eigh(offsets.T @ offsets)[1]
        body = offsets @ axes
        span = [np.max(body[:, k] + self.pebble_radius) - np.min(body[:, k] - self.pebble_radius)
                for k in range(self.dim)]
        return float(max(span) / min(span))

    def __repr__(self):
        return (f"ClumpTemplate(dim={self.dim}, pebbles={len(self.pebble_radius)}, "
                f"volume={self.volume:.4g}, method={self.method!r})")


class ClumpSet:
    """The clumps of a scene: pebble ball indices and mass properties, as lists."""

    def __init__(self, dim):
        self.dim = dim
        self.pebbles, self.body, self.mass, self.centroid = [], [], [], []
        self.principal, self.quat, self.vel, self.omega = [], [], [], []

    def __len__(self):
        return len(self.mass)

    def copy(self):
        other = ClumpSet(self.dim)
        for name, value in self.__dict__.items():
            if isinstance(value, list):
                setattr(other, name, [np.array(v, copy=True) for v in value])
        return other


def add_clump(scene, pebble_pos, pebble_radius, density, vel, omega):
    """Scene.add_clump's work: one rigid clump of pebbles at scene positions."""
    dim = scene.dim
    pos = np.asarray(pebble_pos, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != dim:
        raise InputError(f"add_clump: pebble_pos must have shape (k, {dim}) for a {dim}D "
                         f"scene; got {pos.shape}.")
    density = _positive("density", density, "kg/m^3")
    mass, centroid, inertia, _ = mass_properties(pos, pebble_radius, density)
    moments, axes = _principal(inertia, dim)
    v = _vector("vel", vel, dim, f"({dim},) [m/s]")
    w = _vector("omega", omega, _vec.angular_dim(dim), "a number in 2D, (3,) in 3D [rad/s]")
    w3 = np.array([0.0, 0.0, w[0]]) if dim == 2 else w
    r = pos - centroid
    r3 = np.column_stack([r, np.zeros(len(r))]) if dim == 2 else r
    v_peb = v + np.cross(w3, r3)[:, :dim]
    radius = np.broadcast_to(np.asarray(pebble_radius, dtype=float), (len(pos),))
    ids = scene.add_balls(pos, radius, density, vel=v_peb,
                          omega=np.tile(w, (len(pos), 1)) if dim == 3 else np.full(len(pos), w[0]))
    body = r @ axes
    c = scene.clumps
    c.pebbles.append(ids)
    c.body.append(np.column_stack([body, np.zeros(len(r))]) if dim == 2 else body)
    c.mass.append(np.float64(mass))
    c.centroid.append(centroid)
    c.principal.append(moments)
    c.quat.append(np.array([1.0, 0, 0, 0]) if dim == 2 else quaternion_of(axes))
    c.vel.append(v)
    c.omega.append(w3)
    return len(c) - 1


def add_clumps(scene, template, pos, orientation, density, vel, omega, seed, scale=None):
    """Scene.add_clumps's work: copies of ``template`` at centroids ``pos``, each scaled by
    ``scale`` (one factor per copy, default 1), all pebbles added at once."""
    dim = scene.dim
    if not isinstance(template, ClumpTemplate):
        raise InputError(f"add_clumps: template must be a gr.ClumpTemplate; got "
                         f"{type(template).__name__}.")
    if template.dim != dim:
        raise InputError(f"add_clumps: the template is {template.dim}D, the scene {dim}D.")
    pos = np.asarray(pos, dtype=float).reshape(-1, dim) if np.size(pos) else \
        np.zeros((0, dim))
    if pos.shape[1] != dim or not np.all(np.isfinite(pos)) or len(pos) == 0:
        raise InputError(f"add_clumps: pos must be a finite (n, {dim}) array of centroids "
                         f"[m] with n >= 1; got shape {np.shape(pos)}.")
    n, k = len(pos), len(template.pebble_radius)
    turns = _orientations(orientation, n, dim, seed)
    density = _positive("density", density, "kg/m^3")
    scale = np.ones(n) if scale is None else np.asarray(scale, dtype=float)
    vel = _per_clump(vel, n, dim)
    omega = _per_clump(omega, n, _vec.angular_dim(dim))
    moments, axes = _principal(template.inertia, dim)
    body = template.pebble_pos - template.centroid
    offsets = scale[:, None, None] * np.einsum("kj,nij->nki", body, turns)   # scene frame
    w3 = np.column_stack([np.zeros((n, 2)), omega]) if dim == 2 else omega
    off3 = np.concatenate([offsets, np.zeros((n, k, 1))], axis=2) if dim == 2 else offsets
    v_peb = vel[:, None, :] + np.cross(w3[:, None, :], off3)[:, :, :dim]
    w_peb = np.repeat(omega, k, axis=0)
    ids = scene.add_balls((pos[:, None, :] + offsets).reshape(-1, dim),
                          (scale[:, None] * template.pebble_radius).reshape(-1), density,
                          vel=v_peb.reshape(-1, dim), omega=w_peb[:, 0] if dim == 2 else w_peb)
    c = scene.clumps
    first = len(c)
    for m in range(n):
        c.pebbles.append(ids[m * k:(m + 1) * k])
        if dim == 2:
            c.body.append(np.column_stack([offsets[m], np.zeros(k)]))
            c.principal.append(np.array([1.0, 1.0, density * moments[2] * scale[m] ** 4]))
            c.quat.append(np.array([1.0, 0.0, 0.0, 0.0]))
        else:
            c.body.append(scale[m] * body @ axes)
            c.principal.append(density * moments * scale[m] ** 5)
            c.quat.append(quaternion_of(turns[m] @ axes))
        c.mass.append(np.float64(density * template.volume * scale[m] ** dim))
        c.centroid.append(pos[m].copy())
        c.vel.append(vel[m].copy())
        c.omega.append(w3[m].copy())
    return np.arange(first, first + n)


def _orientations(orientation, n, dim, seed):
    """Rotation matrices (n, dim, dim) from angles (2D), quaternions or matrices (3D),
    or uniformly random ones (seeded) when ``orientation`` is None."""
    rng = np.random.default_rng(seed)
    if orientation is None:
        if dim == 2:
            angle = rng.uniform(0.0, 2 * np.pi, n)
        else:
            q = rng.normal(size=(n, 4))
            return rotation_of(q / np.linalg.norm(q, axis=1, keepdims=True))
    else:
        angle = np.asarray(orientation, dtype=float)
    if dim == 2:
        angle = np.broadcast_to(angle, (n,)) if angle.ndim == 0 or angle.shape == (n,) else None
        if angle is None or not np.all(np.isfinite(angle)):
            raise InputError(f"add_clumps: orientation in 2D is an angle [rad] or {n} angles.")
        c, s = np.cos(angle), np.sin(angle)
        return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    o = angle
    if o.shape in ((4,), (n, 4)):
        q = np.broadcast_to(o, (n, 4))
        norm = np.linalg.norm(q, axis=1, keepdims=True)
        if not np.all(np.isfinite(q)) or np.any(norm == 0):
            raise InputError("add_clumps: orientation quaternions must be finite and non-zero.")
        return rotation_of(q / norm)
    if o.shape in ((3, 3), (n, 3, 3)):
        R = np.broadcast_to(o, (n, 3, 3))
        if not np.allclose(R @ np.swapaxes(R, 1, 2), np.eye(3), atol=1e-9) or \
                np.any(np.linalg.det(R) < 0):
            raise InputError("add_clumps: orientation matrices must be rotations (R R^T = 1, "
                             "det R = +1).")
        return np.array(R)
    raise InputError(f"add_clumps: orientation in 3D is a quaternion (4,) or (n, 4) "
                     f"(w, x, y, z), or rotation matrices (3, 3) or (n, 3, 3); got {o.shape}.")


def _positive(name, value, unit):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"clump: {name} must be a number [{unit}]; got {value!r}.") from None
    if not np.isfinite(v) or v <= 0:
        raise InputError(f"clump: {name} must be finite and > 0 [{unit}]; got {value!r}.")
    return v


def _vector(name, value, width, text):
    if value is None:
        return np.zeros(width)
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.shape != (width,) or not np.all(np.isfinite(v)):
        raise InputError(f"add_clump: {name} must be {text}, finite; got {value!r}.")
    return v


def _per_clump(value, n, width):
    if value is None:
        return np.zeros((n, width))
    v = np.asarray(value, dtype=float)
    if v.shape == (width,) or (width == 1 and v.ndim == 0):
        v = np.broadcast_to(v.reshape(width), (n, width))
    if width == 1 and v.shape == (n,):
        v = v.reshape(n, 1)
    if v.shape != (n, width) or not np.all(np.isfinite(v)):
        raise InputError(f"add_clumps: vel/omega must be ({width},) or ({n}, {width}), finite.")
    return v


class Clumps:
    """The clumps of a running simulation (``sim.clumps``): the state and its two stages.

    All in the scene frame, SI units.

    Attributes
    ----------
    pos, vel : (n, dim) [m], [m/s]
        Centroid and its velocity.
    omega : (n,) in 2D, (n, 3) in 3D [rad/s]
    orientation : (n, 4) in 3D, (n,) in 2D
        Unit quaternions (w, x, y, z), body (principal axes) -> scene; in 2D the angle
        [rad] turned since the clump was added.
    mass : (n,) [kg]
    inertia : (n, 3, 3) in 3D, (n,) in 2D [kg m^2]
        The tensor about the centroid (the union of the pebbles); in 2D the moment about z.
    pebble_ball, pebble_clump : (k,) int
        Each pebble's ball index (``sim.balls``) and clump; ``body`` (n_balls,): each
        ball's clump, -1 for a free ball. ``pebble_pos`` (k, dim): the pebbles now [m].
    """

    def __init__(self, clump_set, balls, rotation):
        dim = self.dim = clump_set.dim
        n = len(clump_set)
        counts = [len(p) for p in clump_set.pebbles]
        self.start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.pebble_ball = np.concatenate(clump_set.pebbles).astype(np.int64) if n else \
            np.zeros(0, dtype=np.int64)
        self.pebble_body = np.concatenate(clump_set.body) if n else np.zeros((0, 3))
        self.pos = np.array(clump_set.centroid, dtype=float).reshape(n, dim)
        self.vel = np.array(clump_set.vel, dtype=float).reshape(n, dim)
        self.quat = np.array(clump_set.quat, dtype=float).reshape(n, 4)
        self.principal = np.array(clump_set.principal, dtype=float).reshape(n, 3)
        self.mass = np.array(clump_set.mass, dtype=float).reshape(n)
        self.angular = np.array(clump_set.omega, dtype=float).reshape(n, 3)
        R = rotation_of(self.quat)
        self.momentum = np.einsum("nij,nj,nkj,nk->ni", R, self.principal, R, self.angular) \
            if n else np.zeros((0, 3))
        self.force = np.zeros((n, dim))
        self.moment = np.zeros((n, 3))
        self.rotation = rotation
        self._kernels = clump_kernels(dim, rotation)
        self._attach(balls)

    def _attach(self, balls):
        """Per-ball tables: which clump owns each ball, the kernels' hold codes (2 for a
        pebble, moved by its clump; 1 for a fixed ball), and the pebbles' masses (their
        clump's: the dashpot's effective mass, as PFC's, and the gather's weight)."""
        n = len(self.mass)
        self.pebble_clump = np.repeat(np.arange(n), np.diff(self.start))
        self.body = np.full(len(balls), -1, dtype=np.int64)
        self.body[self.pebble_ball] = self.pebble_clump
        self._balls = balls
        self.hold = balls.fixed.astype(np.uint8)
        self.hold[self.pebble_ball] = 2
        balls.mass[self.pebble_ball] = self.mass[self.pebble_clump]
        balls.inertia[self.pebble_ball] = self.principal[self.pebble_clump].mean(axis=1) if \
            self.dim == 3 else self.principal[self.pebble_clump, 2]
        offset = np.linalg.norm(self.pebble_body, axis=1) + balls.radius[self.pebble_ball]
        self.reach = np.zeros(n)
        self.smallest = np.full(n, np.inf)
        np.maximum.at(self.reach, self.pebble_clump, offset)
        np.minimum.at(self.smallest, self.pebble_clump, balls.radius[self.pebble_ball])

    def __len__(self):
        return len(self.mass)

    def arrays(self):
        """The state as the kernels of :mod:`granular.rigid` take it (a plain tuple)."""
        return (self.pos, self.vel, self.quat, self.momentum, self.angular, self.mass,
                self.principal, self.force, self.moment, self.start, self.pebble_ball,
                self.pebble_body, self.reach, self.smallest)

    # -------------------------------------------------------------- the two stages
    def kick_and_drift(self, balls, pos_at_build, alpha, dt):
        """v, L to t + dt/2; x, q to t + dt; pebbles placed. (loss [J], moved [m])"""
        return self._kernels[0](self.arrays(), (balls.pos, balls.vel, balls.angular,
                                                pos_at_build), alpha, dt)

    def gather_and_kick(self, balls, gravity, alpha, dt_kick, dt_full):
        """Pebble forces summed onto the clumps, then v, L by dt_kick. (loss, step bound)"""
        return self._kernels[1](self.arrays(), (balls.pos, balls.vel, balls.angular,
                                                balls.force, balls.torque_angular,
                                                balls.mass), gravity, alpha, dt_kick, dt_full)

    # -------------------------------------------------------------- views
    @property
    def omega(self):
        return self.angular[:, 2] if self.dim == 2 else self.angular

    @property
    def orientation(self):
        if self.dim == 2:
            return 2.0 * np.arctan2(self.quat[:, 3], self.quat[:, 0])
        return self.quat

    @property
    def inertia(self):
        if self.dim == 2:
            return self.principal[:, 2].copy()
        R = rotation_of(self.quat)
        return np.einsum("nij,nj,nkj->nik", R, self.principal, R)

    @property
    def pebble_pos(self):
        """Pebble centres now, (k, dim) [m], in clump order (``pebble_clump`` says whose)."""
        return self._balls.pos[self.pebble_ball]

    # -------------------------------------------------------------- ledger, exits, dt
    def energy(self, gravity, which=slice(None)):
        """(kinetic, rotational, gravity potential) of the clumps (``which`` of them) [J]."""
        m = self.mass[which]
        kinetic = 0.5 * float(np.sum(m * np.sum(self.vel[which] ** 2, axis=1)))
        rotational = 0.5 * float(np.sum(self.angular[which] * self.momentum[which]))
        return kinetic, rotational, -float(np.sum(m * (self.pos[which] @ gravity)))

    def whole(self, out):
        """``out`` (ball indices) with every pebble of each clump it touches."""
        hit = np.unique(self.body[out][self.body[out] >= 0])
        if hit.size == 0:
            return out
        extra = self.pebble_ball[np.isin(self.pebble_clump, hit)]
        return np.union1d(out, extra)

    def removed_energy(self, out, gravity):
        """Kinetic and potential energy of the clumps whose pebbles are ``out``."""
        return sum(self.energy(gravity, np.unique(self.body[out][self.body[out] >= 0])))

    def renumber(self, keep, balls):
        """Drop the clumps whose pebbles were removed (``keep`` False); renumber the rest."""
        alive = np.ones(len(self), dtype=bool)
        alive[np.unique(self.body[~keep][self.body[~keep] >= 0])] = False
        new_ball = np.cumsum(keep) - 1
        pebble_kept = alive[self.pebble_clump]
        for name in ("pos", "vel", "quat", "principal", "mass", "angular", "momentum",
                     "force", "moment"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[alive]))
        counts = np.diff(self.start)[alive]
        self.start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.pebble_ball = new_ball[self.pebble_ball[pebble_kept]].astype(np.int64)
        self.pebble_body = np.ascontiguousarray(self.pebble_body[pebble_kept])
        self._attach(balls)

    def critical_timestep(self, model, dim, has_walls, coordination=None):
        """A-priori critical timestep [s] of the clumps: each clump a rigid body on the
        springs of ``2 dim`` contacts per pebble (as for a ball), in translation and in
        rotation about each principal axis (its moment on the shear springs at the
        largest lever about that axis: a pebble's distance from it plus its radius)."""
        if len(self) == 0:
            return np.inf
        z = 2 * dim if coordination is None else coordination
        r = self.smallest
        kn, ks = model.stiffness(r, -np.ones_like(r) if has_walls else r, dim)
        springs = z * np.diff(self.start)
        ks_used = ks if model.friction else 0.0
        dt = np.sqrt(self.mass / (springs * (kn + ks_used))).min()
        if self.rotation and model.friction:
            for axis in range(3) if dim == 3 else (2,):
                across = np.delete(self.pebble_body, axis, axis=1)
                lever = np.zeros(len(self))
                np.maximum.at(lever, self.pebble_clump,
                              np.linalg.norm(across, axis=1) + self._balls.radius[self.pebble_ball])
                dt = min(dt, np.sqrt(self.principal[:, axis] / (springs * ks * lever ** 2)).min())
        return float(dt * model.timestep_factor())
